"""Per-body hydrodynamics of N AUVs, vectorised over the AUVs; written into `xfrc_applied` every substep.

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

    def wrench(
        self, R: np.ndarray, v: np.ndarray, w_body: np.ndarray, current: np.ndarray, action: np.ndarray
    ) -> np.ndarray:
        """World-frame [force, torque] [N, 6] for rotations R [N, 3, 3] (world from body), linear velocity
        v [N, 3] (world), angular velocity w_body [N, 3] (body), current [N, 3] (world), action [N] int."""
        Rt = R.transpose(0, 2, 1)
        vr = (Rt @ (v - current)[:, :, None])[:, :, 0]  # relative velocity, body frame
        f_drag = -(self.lin + self.quad * np.abs(vr)) * vr
        t_body = -(self.alin + self.aquad * np.abs(w_body)) * w_body
        t_body[:, 2] += self.fin * np.maximum(vr[:, 0], 0.0) * vr[:, 1]
        # body -> world for [thrust + drag, drag, torque] in one product
        stack = np.stack([f_drag + self.action_force[action], f_drag, t_body], axis=2)  # [N, 3, 3]
        world = R @ stack
        out = np.empty((len(v), 6))
        out[:, :3] = world[:, :, 0]
        zb = R[:, :, 2]
        fd = world[:, :, 1]
        h = self.cp_height
        t = world[:, :, 2]
        out[:, 3] = t[:, 0] + self.restoring * zb[:, 1] + h * (zb[:, 1] * fd[:, 2] - zb[:, 2] * fd[:, 1])
        out[:, 4] = t[:, 1] - self.restoring * zb[:, 0] + h * (zb[:, 2] * fd[:, 0] - zb[:, 0] * fd[:, 2])
        out[:, 5] = t[:, 2] + h * (zb[:, 0] * fd[:, 1] - zb[:, 1] * fd[:, 0])
        return out
