"""The AUVs' cameras: OpenGL off-screen (EGL) or the ray-cast backend, and the geometric pipe-in-view test.

OpenGL settings that keep a 64x64 render at a few ms on Mesa: shadows and reflections off, no multisampling,
low geometry quality (model), and an off-screen buffer the size of the camera image.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numba import njit

from auv_torchrl.sim.entities import WATER_RGB

_FLAGS_OFF = (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION)


def _scene_flags(scene, fog: bool) -> None:
    for f in _FLAGS_OFF:
        scene.flags[f] = 0
    scene.flags[mujoco.mjtRndFlag.mjRND_FOG] = 1 if fog else 0
    scene.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = 1


def raycast_options(cam_cfg) -> dict:
    """RaycastCamera settings that give the task's look: MuJoCo's lights (headlight and sun), the sand
    texture, and either the OpenGL fog (`water=fog`) or the exponential underwater optics."""
    opts = dict(lighting="mujoco", textures=True, water_rgb=WATER_RGB)
    if cam_cfg.water == "fog":
        opts["fog"] = (cam_cfg.fog_start, cam_cfg.fog_end)
    else:
        opts.update(attenuation=cam_cfg.attenuation, backscatter=cam_cfg.backscatter)
    return opts


class CameraSet:
    """One camera per AUV. `render(physics, out [N, H, W, 3], which [N] bool)` fills the selected rows."""

    def __init__(self, physics, cam_cfg, names, cam_ids, body_ids, patch_ids=(), patch_tile=4.0):
        self.size = int(cam_cfg.size)
        self.backend = cam_cfg.backend
        self.names = list(names)
        self.cam_ids = np.asarray(cam_ids)
        self.tan_half = math.tan(math.radians(cam_cfg.fovy) / 2)
        self.view_range = float(cam_cfg.view_range)
        model = physics.model.ptr
        if self.backend == "raycast":
            from auv_torchrl.sim.camera.raycast import RaycastCamera  # lazy: another engineer's module

            self._cams = [
                RaycastCamera(model, n, self.size, cam_cfg.fovy, int(b), **raycast_options(cam_cfg))
                for n, b in zip(names, body_ids, strict=True)
            ]
            self._renderer = None
        else:
            self._cams = None
            self._renderer = mujoco.Renderer(model, self.size, self.size)
            self._opts = []
            for i in range(len(names)):
                opt = mujoco.MjvOption()
                opt.geomgroup[:] = (1, 1, 0, 0, 0, 0)
                if i < len(patch_ids):
                    opt.geomgroup[3 + i] = 1  # its own floor patch
                else:
                    opt.geomgroup[2] = 1  # no patch left for this camera: the plane
                self._opts.append(opt)
        self.patch_ids = np.asarray(patch_ids, dtype=np.int64)
        self.patch_tile = float(patch_tile)
        self._overview = None

    def render(self, physics, out: np.ndarray, which: np.ndarray) -> None:
        data = physics.data.ptr
        if self._cams is None and len(self.patch_ids):
            self._place_patches(physics)
        for i in np.flatnonzero(which):
            if self._cams is not None:
                out[i] = self._cams[i].render(data)
            else:
                r = self._renderer
                r.update_scene(data, camera=int(self.cam_ids[i]), scene_option=self._opts[i])
                _scene_flags(r.scene, fog=True)
                r.render(out=out[i])

    def _place_patches(self, physics) -> None:
        """Centre camera i's floor patch 6 m ahead of it, on the texture's grid, then update kinematics."""
        model, data = physics.model.ptr, physics.data.ptr
        k = len(self.patch_ids)
        cpos = data.cam_xpos[self.cam_ids[:k]]
        look = -data.cam_xmat[self.cam_ids[:k]].reshape(-1, 3, 3)[:, :2, 2]
        norm = np.maximum(np.linalg.norm(look, axis=1, keepdims=True), 1e-9)
        centre = cpos[:, :2] + 6.0 * look / norm
        pos = np.zeros((k, 3))
        pos[:, :2] = np.round(centre / self.patch_tile) * self.patch_tile
        data.mocap_pos[self.patch_ids] = pos
        mujoco.mj_kinematics(model, data)

    def pipe_in_view(self, physics, route, z_top: float) -> np.ndarray:
        """True where some point of the pipe's top line (every 1 m, at height z_top) lies inside the
        camera's view frustum and within view_range: geometry only, no occlusion test."""
        data = physics.data.ptr
        out = np.empty(len(self.cam_ids), dtype=np.bool_)
        _in_view(
            route.points, z_top, data.cam_xpos[self.cam_ids], data.cam_xmat[self.cam_ids], self.tan_half,
            self.view_range**2, out,
        )  # fmt: skip
        return out

    def render_overview(self, physics, height: int, width: int, lookat, azimuth_deg: float) -> np.ndarray:
        """A chase view of the formation, fog off, for videos (uint8 [H, W, 3])."""
        model = physics.model.ptr
        if self._overview is None or self._overview[1] != (height, width):
            if self._overview is not None:
                self._overview[0].close()
            g = model.vis.global_
            old = (g.offwidth, g.offheight)
            g.offwidth, g.offheight = max(width, old[0]), max(height, old[1])
            try:
                self._overview = (mujoco.Renderer(model, height, width), (height, width))
            finally:
                g.offwidth, g.offheight = old
        r = self._overview[0]
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = lookat
        cam.distance = 18.0
        cam.azimuth = azimuth_deg
        cam.elevation = -35.0
        r.update_scene(physics.data.ptr, camera=cam)
        _scene_flags(r.scene, fog=False)
        return r.render().copy()

    def close(self) -> None:
        for item in (self._renderer, self._overview[0] if self._overview else None):
            if item is not None:
                item.close()
        self._renderer = None
        self._overview = None


@njit(cache=True, nogil=True)
def _in_view(points, z_top, cpos, cmat, tan_half, range2, out):
    """CameraSet.pipe_in_view over every second route sample, compiled. cmat [N, 9]: each camera's rotation
    (columns right, up, backward); a point's coordinates in the camera frame in the order numpy's einsum
    summed them (tested equal)."""
    for n in range(len(cpos)):
        c = cmat[n]
        out[n] = False
        for p in range(0, len(points), 2):
            r0, r1, r2 = points[p, 0] - cpos[n, 0], points[p, 1] - cpos[n, 1], z_top - cpos[n, 2]
            depth = -(r0 * c[2] + r1 * c[5] + r2 * c[8])
            lim = depth * tan_half
            if depth > 0 and r0 * r0 + r1 * r1 + r2 * r2 <= range2:
                if (
                    abs(r0 * c[0] + r1 * c[3] + r2 * c[6]) <= lim
                    and abs(r0 * c[1] + r1 * c[4] + r2 * c[7]) <= lim
                ):
                    out[n] = True
                    break
