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
        self._coef = (*self.lin.tolist(), *self.quad.tolist(), *self.alin.tolist(), *self.aquad.tolist())
        self._thrust = [tuple(f) for f in self.action_force.tolist()]

    def wrench(
        self, R: np.ndarray, v: np.ndarray, w_body: np.ndarray, current: np.ndarray, action: np.ndarray
    ) -> np.ndarray:
        """World-frame [force, torque] [N, 6] for rotations R [N, 3, 3] (world from body), linear velocity
        v [N, 3] (world), angular velocity w_body [N, 3] (body), current [N, 3] (world), action [N] int.

        Plain floats, one AUV at a time: with N = 3 the ~40 numpy calls of a vectorised form cost more
        than the arithmetic (measured in docs/SIM.md); this runs every physics substep."""
        l0, l1, l2, q0, q1, q2, a0, a1, a2, b0, b1, b2 = self._coef  # linear, quadratic, angular ones
        rest, h, fin, thrust = self.restoring, self.cp_height, self.fin, self._thrust
        rows = []
        for (x, y, z), (vx, vy, vz), (cx, cy, cz), (p, q, r), a in zip(
            R.tolist(), v.tolist(), current.tolist(), w_body.tolist(), action.tolist(), strict=True
        ):
            # x, y, z: rows of R; its columns are the body axes in the world frame
            dx, dy, dz = vx - cx, vy - cy, vz - cz
            u = x[0] * dx + y[0] * dy + z[0] * dz  # relative velocity, body frame: R^T (v - c)
            s = x[1] * dx + y[1] * dy + z[1] * dz
            w = x[2] * dx + y[2] * dy + z[2] * dz
            fu, fs, fw = -(l0 + q0 * abs(u)) * u, -(l1 + q1 * abs(s)) * s, -(l2 + q2 * abs(w)) * w
            tu = -(a0 + b0 * abs(p)) * p
            ts = -(a1 + b1 * abs(q)) * q
            tw = -(a2 + b2 * abs(r)) * r + fin * max(u, 0.0) * s
            ku, ks, kw = thrust[a]
            gu, gs, gw = fu + ku, fs + ks, fw + kw
            # the drag in the world frame, acting h above the CG along the body z axis (x[2], y[2], z[2])
            ex = x[0] * fu + x[1] * fs + x[2] * fw
            ey = y[0] * fu + y[1] * fs + y[2] * fw
            ez = z[0] * fu + z[1] * fs + z[2] * fw
            zx, zy, zz = x[2], y[2], z[2]
            rows.append(
                (
                    x[0] * gu + x[1] * gs + x[2] * gw,
                    y[0] * gu + y[1] * gs + y[2] * gw,
                    z[0] * gu + z[1] * gs + z[2] * gw,
                    x[0] * tu + x[1] * ts + x[2] * tw + rest * zy + h * (zy * ez - zz * ey),
                    y[0] * tu + y[1] * ts + y[2] * tw - rest * zx + h * (zz * ex - zx * ez),
                    z[0] * tu + z[1] * ts + z[2] * tw + h * (zx * ey - zy * ex),
                )
            )
        return np.array(rows, dtype=np.float64).reshape(len(rows), 6)
