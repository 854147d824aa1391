"""Per-body hydrodynamics of N AUVs, written into `xfrc_applied` every substep.

All from the velocity relative to the water, v_r = v - c, with c the current at each AUV's own position:
- damping, body frame: F = -(D_lin + D_quad |v_r|) v_r per axis (surge, sway, heave);
- thrust, body frame: the held action pushes along one axis with the force that balances the damping at
  that axis's steady speed (cruise_speed, sway_speed, heave_speed): T = D_lin s + D_quad s^2;
- tail fins (weathervane): yaw moment N = k max(u_r, 0) v_r turns the nose into the flow it moves through;
- angular damping per axis; restoring moment m g BG (z_body x e_z) from the centre of buoyancy above the
  centre of gravity; the damping force acts a little above the CG, so the current tilts the hull.
Gravity is off in the model: the vehicle is neutrally buoyant, only the restoring couple is left.
"""

from __future__ import annotations

import numpy as np
from numba import njit

G = 9.81

# body-frame thrust direction of each action: 0 up, 1 down, 2 left, 3 right, 4 front, 5 back
# (row 6, reached with action -1: coast, no thrust; composer level only, for tests and diagnostics)
ACTION_AXES = np.array(
    [[0, 0, 1], [0, 0, -1], [0, 1, 0], [0, -1, 0], [1, 0, 0], [-1, 0, 0], [0, 0, 0]], dtype=np.float64
)


class Hydrodynamics:
    def __init__(self, auv_cfg):
        c = auv_cfg
        self.lin = np.asarray(c.linear_damping, dtype=np.float64)
        self.quad = np.asarray(c.quadratic_damping, dtype=np.float64)
        self.alin = np.asarray(c.angular_linear_damping, dtype=np.float64)
        self.aquad = np.asarray(c.angular_quadratic_damping, dtype=np.float64)
        speeds = np.array([c.cruise_speed, c.sway_speed, c.heave_speed], dtype=np.float64)
        self.thrust = self.lin * speeds + self.quad * speeds**2  # N per axis (surge, sway, heave)
        self.restoring = float(c.mass) * G * float(c.metacentric_height)
        self.cp_height = float(c.pressure_centre_height)
        self.fin = float(c.fin_yaw_gain)
        self.action_force = ACTION_AXES * self.thrust[np.abs(ACTION_AXES).argmax(1)][:, None]  # [7, 3]
        self.coef = np.array(
            [*self.lin, *self.quad, *self.alin, *self.aquad, self.restoring, self.cp_height, self.fin]
        )

    def wrench(
        self, R: np.ndarray, v: np.ndarray, w_body: np.ndarray, current: np.ndarray, action: np.ndarray
    ) -> np.ndarray:
        """World-frame [force, torque] [N, 6] for rotations R [N, 3, 3] (world from body), linear velocity
        v [N, 3] (world), angular velocity w_body [N, 3] (body), current [N, 3] (world), action [N] int."""
        n = len(R)
        qvel = np.ascontiguousarray(np.concatenate([v, w_body], axis=1), dtype=np.float64)
        out = np.zeros((n, 6))
        apply_wrench(
            np.zeros(7 * n), qvel.ravel(), np.ascontiguousarray(R, dtype=np.float64).reshape(n, 9), out,
            np.arange(n) * 7, np.arange(n) * 6, np.arange(n), np.ascontiguousarray(current, dtype=np.float64),
            np.asarray(action, dtype=np.int64), np.zeros(n, dtype=np.bool_), np.zeros((n, 7)), self.coef,
            self.action_force,
        )  # fmt: skip
        return out


@njit(cache=True, nogil=True)
def apply_wrench(qpos, qvel, xmat, xfrc, qadr, vadr, body_ids, current, action, done, frozen, coef, thrust):
    """One physics substep's hydrodynamics, written into MjData's arrays in place: for AUV i (free joint at
    qpos[qadr[i]:+7], qvel[vadr[i]:+6], body body_ids[i]) the wrench of the module's model into
    xfrc[body_ids[i]], or, once it is done, no wrench and its pose held at frozen[i] with zero velocity.
    The wrench in the order of operations of the plain-float Python this replaced (states bit-identical)."""
    l0, l1, l2 = coef[0], coef[1], coef[2]  # linear damping: surge, sway, heave
    q0, q1, q2 = coef[3], coef[4], coef[5]  # quadratic damping
    a0, a1, a2 = coef[6], coef[7], coef[8]  # angular linear damping
    b0, b1, b2 = coef[9], coef[10], coef[11]  # angular quadratic damping
    rest, h, fin = coef[12], coef[13], coef[14]  # restoring moment, drag's height above the CG, fin gain
    for i in range(len(body_ids)):
        f = xfrc[body_ids[i]]
        if done[i]:
            f[:] = 0.0
            qpos[qadr[i] : qadr[i] + 7] = frozen[i]
            qvel[vadr[i] : vadr[i] + 6] = 0.0
            continue
        R = xmat[body_ids[i]]  # rows x = R[0:3], y = R[3:6], z = R[6:9]; columns are the body axes
        va = vadr[i]
        dx, dy, dz = qvel[va] - current[i, 0], qvel[va + 1] - current[i, 1], qvel[va + 2] - current[i, 2]
        p, q, r = qvel[va + 3], qvel[va + 4], qvel[va + 5]
        u = R[0] * dx + R[3] * dy + R[6] * dz  # relative velocity, body frame: R^T (v - c)
        s = R[1] * dx + R[4] * dy + R[7] * dz
        w = R[2] * dx + R[5] * dy + R[8] * dz
        fu, fs, fw = -(l0 + q0 * abs(u)) * u, -(l1 + q1 * abs(s)) * s, -(l2 + q2 * abs(w)) * w
        tu = -(a0 + b0 * abs(p)) * p
        ts = -(a1 + b1 * abs(q)) * q
        tw = -(a2 + b2 * abs(r)) * r + fin * (0.0 if 0.0 > u else u) * s  # Python's max(u, 0.0)
        k = thrust[action[i]]  # action -1 wraps to the last row (coast), as in Python
        gu, gs, gw = fu + k[0], fs + k[1], fw + k[2]
        # the drag in the world frame, acting h above the CG along the body z axis (R[2], R[5], R[8])
        ex = R[0] * fu + R[1] * fs + R[2] * fw
        ey = R[3] * fu + R[4] * fs + R[5] * fw
        ez = R[6] * fu + R[7] * fs + R[8] * fw
        zx, zy, zz = R[2], R[5], R[8]
        f[0] = R[0] * gu + R[1] * gs + R[2] * gw
        f[1] = R[3] * gu + R[4] * gs + R[5] * gw
        f[2] = R[6] * gu + R[7] * gs + R[8] * gw
        f[3] = R[0] * tu + R[1] * ts + R[2] * tw + rest * zy + h * (zy * ez - zz * ey)
        f[4] = R[3] * tu + R[4] * ts + R[5] * tw - rest * zx + h * (zz * ex - zx * ez)
        f[5] = R[6] * tu + R[7] * ts + R[8] * tw + h * (zx * ey - zy * ex)
