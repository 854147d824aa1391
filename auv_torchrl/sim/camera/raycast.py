"""Ray-cast underwater camera: one ray per pixel, Lambertian shading, water optics.

Every ray that can reach a solid (pipe, AUVs) is cast by MuJoCo's `mj_multiRay`; planes (the seabed) are
met in closed form, and a ray whose bounding tests say it can only meet a plane is not cast. The per-pixel
loops are compiled (numba, `auv_torchrl.sim.camera.raycast_kernels`).

A drop-in for the OpenGL camera (`env.camera.backend=raycast`): same pose (data.cam_xpos / cam_xmat), same
perspective as MuJoCo's renderer (fovy is vertical, pixel centres), so what is visible agrees with OpenGL.
Image formation per pixel, distance d along the ray (docs/CAMERA.md):

    I = J * exp(-c * d) + water_rgb * (1 - exp(-b * d)),   J = rgb_geom * (ambient + (1 - ambient) * max(0, n.l))

c and b are per channel (red attenuates first); a miss is d = inf, i.e. the water colour.
"""

from __future__ import annotations

import mujoco
import numpy as np

from auv_torchrl.errors import ConfigError
from auv_torchrl.sim.camera import raycast_kernels as kernels
from auv_torchrl.sim.camera.raycast_scene import (
    FlatScene,
    camera_ray_directions,
    frustum_planes,
    ray_visible_geoms,
)
from auv_torchrl.sim.camera.raycast_shading import MujocoLights, PlaneTextures, geom_colours
from auv_torchrl.sim.entities import WATER_RGB

# Turbid coastal water (a dark object fades out over ~10-15 m, like the env's OpenGL fog), per metre, (R, G, B):
# red is absorbed ~3x faster than green-blue. The water colour is the env's fog colour.
DEFAULT_ATTENUATION = (0.40, 0.14, 0.12)
DEFAULT_BACKSCATTER = (0.14, 0.14, 0.14)
DEFAULT_WATER_RGB = WATER_RGB
# MuJoCo's default visible groups (mjvOption.geomgroup): 0, 1 and 2.
DEFAULT_GEOMGROUP = (1, 1, 1, 0, 0, 0)


class RaycastCamera:
    """Per-pixel ray-cast camera for one named MuJoCo camera; `render(data)` -> uint8 [H, W, 3].

    After each `render` (or `cast`), `geom_ids` [H, W] int32 holds the hit geom per pixel (-1: miss) and
    `depth` [H, W] the distance along each ray (inf: miss). `exclude_body_id` is the AUV's own body: its geoms
    are never hit (mj_multiRay bodyexclude). A hit beyond `max_distance` (default: `visibility()`, where the
    water hides a surface to half a grey level) counts as a miss. With `flatten` (default) planes are met in
    closed form and the other rays go into a `FlatScene` copy of the hittable solids; with `cull` (default)
    only the solids in the view frustum, and only the rays that may meet one of them before their plane hit
    (bounding sphere, then bounding box), are cast: the same hits, several times faster. Without `flatten`
    (or with geom types the copy does not support) every ray goes to mj_multiRay on the full model. Geom
    visibility (group, rgba alpha) and sizes are read once, at construction. `noise_std` (0..1 intensity
    units) adds Gaussian sensor noise from a numpy Generator seeded by `seed` (`reseed` resets it); it is 0
    by default, and then a render is a pure function of the state.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        camera_name: str,
        size: int | tuple[int, int],
        fovy: float | None = None,
        exclude_body_id: int = -1,
        *,
        attenuation=DEFAULT_ATTENUATION,
        backscatter=DEFAULT_BACKSCATTER,
        water_rgb=DEFAULT_WATER_RGB,
        light_dir=None,
        ambient: float = 0.35,
        noise_std: float = 0.0,
        seed: int | None = None,
        max_distance: float | None = None,
        geomgroup=DEFAULT_GEOMGROUP,
        flg_static: bool = True,
        flatten: bool = True,
        cull: bool = True,
        lighting: str = "lambert",
        textures: bool = False,
        fog=None,
    ):
        self.model = model
        self.cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera_name)
        if self.cam_id < 0:
            raise ConfigError(f"raycast camera: no camera named {camera_name!r} in the model")
        h, w = (size, size) if np.isscalar(size) else size
        self.height, self.width = int(h), int(w)
        if self.height < 1 or self.width < 1:
            raise ConfigError(f"raycast camera: size must be positive, got {size!r}")
        self.fovy = float(model.cam_fovy[self.cam_id] if fovy is None else fovy)
        if not 0.0 < self.fovy < 180.0:
            raise ConfigError(f"env.camera.fovy must lie in (0, 180) degrees, got {self.fovy}")
        self.exclude_body_id = int(exclude_body_id)
        self.attenuation = _rgb(attenuation, "attenuation")
        self.backscatter = _rgb(backscatter, "backscatter")
        self.water_rgb = _rgb(water_rgb, "water_rgb")
        self.ambient = float(ambient)
        self.noise_std = float(noise_std)
        if self.noise_std < 0 or not 0.0 <= self.ambient <= 1.0:
            raise ConfigError("raycast camera: noise_std must be >= 0 and ambient in [0, 1]")
        self.rng = np.random.default_rng(seed)
        self.fog = None if fog is None else tuple(float(v) for v in fog)
        if self.fog is not None and not (len(self.fog) == 2 and 0.0 <= self.fog[0] < self.fog[1]):
            raise ConfigError(f"raycast camera: fog must be (start, end) with 0 <= start < end, got {fog!r}")
        self._dirs_cam = camera_ray_directions(self.height, self.width, self.fovy)
        self._eye_depth = np.ascontiguousarray(-self._dirs_cam[:, 2], dtype=np.float32)  # depth per metre
        self.max_distance = float(self.visibility() if max_distance is None else max_distance)
        self.geomgroup = None if geomgroup is None else np.asarray(geomgroup, dtype=np.uint8).reshape(-1)
        if self.geomgroup is not None and self.geomgroup.size != mujoco.mjNGROUP:
            raise ConfigError(f"raycast camera: geomgroup needs {mujoco.mjNGROUP} flags, got {geomgroup!r}")
        self.flg_static = bool(flg_static)
        self._light_dir = None if light_dir is None else _unit(light_dir)
        self._light_id = _first_directional_light(model)
        if lighting not in ("lambert", "mujoco"):
            raise ConfigError(f"raycast camera: lighting must be 'lambert' or 'mujoco', got {lighting!r}")
        self.lighting = lighting
        if lighting == "mujoco":
            self._mj_lights = MujocoLights(model)
        visible = ray_visible_geoms(model, self.geomgroup, self.flg_static, self.exclude_body_id)
        self.textures = PlaneTextures(model, visible, model.ngeom + 1) if textures else None
        is_plane = model.geom_type[visible] == mujoco.mjtGeom.mjGEOM_PLANE
        self._planes, solids = visible[is_plane], visible[~is_plane]
        self.flat = FlatScene(model, solids) if flatten and FlatScene.supports(model, solids) else None
        self._cull = bool(cull)
        self._frustum = frustum_planes(self.height, self.width, self.fovy)
        self._tan_half = float(np.tan(np.deg2rad(self.fovy) / 2.0))
        self._pixels = np.arange(self.height * self.width, dtype=np.int64).reshape(self.height, self.width)
        has_plane = bool(is_plane.any())
        self._direct_cutoff = 1e10 if has_plane else self.max_distance  # older MuJoCo culls radius-0 planes

        n = self.height * self.width
        self._vec = np.empty((n, 3))
        self._geomid = np.empty(n, dtype=np.int32)
        self._dist = np.empty(n)
        self._normal = np.empty((n, 3))
        self.geom_ids = self._geomid.reshape(self.height, self.width)
        self.depth = self._dist.reshape(self.height, self.width)
        self._keep = np.empty(0 if self.flat is None else len(solids), dtype=np.int64)
        self._ray_idx, self._sub_vec = np.empty(n, dtype=np.int64), np.empty((n, 3))
        self._sub_geom, self._sub_dist = np.empty(n, dtype=np.int32), np.empty(n)
        self._sub_normal = np.empty((n, 3))
        self._plane_size = np.ascontiguousarray(model.geom_size[self._planes, :2], dtype=np.float64)
        # Shading (raycast_kernels.shade) works in float32, 0..255 units.
        f32 = np.float32
        colour = 255.0 * geom_colours(model).T  # [3, ngeom + 1]; textured planes' texels after it
        if self.textures is not None:
            colour = np.concatenate([colour, self.textures.columns], axis=1)
        self._colour = np.ascontiguousarray(colour.T, dtype=f32)  # [C, 3]: a pixel's channels side by side
        self._neg_coef = -np.concatenate([self.attenuation, self.backscatter]).astype(f32)
        self._water255 = (255.0 * self.water_rgb).astype(f32)
        self._water_half = self._water255 + f32(0.5)
        self._fog = np.asarray(() if self.fog is None else self.fog, dtype=np.float64)
        self._no_noise = np.empty((3, 0), dtype=f32)
        self._no_ids = np.empty(0, dtype=np.int32)
        self._tex = (self.textures or PlaneTextures(model, visible[:0], 0)).kernel_args()
        # lambert: a light fixed in the world (or given) is read once; one on a moving body at every render
        self._neg_light = np.array([0.0, 0.0, 1.0])
        self._light_moves = False
        if self._light_dir is not None:
            self._neg_light = -self._light_dir
        elif self._light_id >= 0:
            lid = self._light_id
            if model.light_bodyid[lid] == 0 and model.light_mode[lid] == mujoco.mjtCamLight.mjCAMLIGHT_FIXED:
                self._neg_light = -_unit(model.light_dir[lid])
            else:
                self._light_moves = lighting == "lambert"  # MuJoCo's lights are read per render anyway
        if lighting == "mujoco":
            lights = self._mj_lights
            self._ambient, self._diffuse = lights.ambient, lights.diffuse
            self._headlight, self._light_ids = lights.headlight, np.array(lights.light_ids, dtype=np.int64)
            self._fixed_towards = np.empty((0, 3))
        else:  # ambient + (1 - ambient) max(0, n . -l): one white light
            self._ambient = np.full(3, self.ambient, dtype=f32)
            self._diffuse = np.full((3, 1), 1.0 - self.ambient, dtype=f32)
            self._headlight, self._light_ids = False, np.empty(0, dtype=np.int64)
            self._fixed_towards = self._neg_light.reshape(1, 3).copy()

        self._data = None  # the MjData whose views `_views` holds
        plane_slot = np.full(model.ngeom, -1, dtype=np.int64)
        plane_slot[self._planes] = np.arange(len(self._planes))
        self._sub_views = {}
        to_full = self._no_ids if self.flat is None else self.flat.to_full
        self._merge_args = (self._sub_geom, self._sub_dist, self._sub_normal, to_full, self.max_distance,
                            self._geomid, self._dist, self._normal)  # fmt: skip
        if self.flat is not None:
            flat = self.flat
            self._prepare_args = (
                self._planes, self._plane_size, flat.geom_ids, flat.radius, flat.aabb, self._cull,
                self._frustum, self._tan_half, self._pixels, self.max_distance, self._geomid, self._dist,
                self._keep, self._ray_idx, self._sub_vec, *flat.kernel_args(),
            )  # fmt: skip
        self._shade_args = (
            self._dirs_cam, self._colour, plane_slot, self._planes, *self._tex, self._headlight, self._light_ids,
            self._fixed_towards, self._ambient, self._diffuse, lighting == "mujoco",
            self._fog, self._eye_depth, self._neg_coef, self._water255, self._water_half,
        )  # fmt: skip

    def visibility(self) -> float:
        """Distance (m) beyond which a surface changes no pixel by half a grey level: the ray cutoff.

        Both exp(-c d) * 255 and the missing backscatter water * exp(-b d) * 255 are below 0.5 there. With
        `fog`, the distance at which the most oblique ray reaches the fog's end depth: all water beyond."""
        if self.fog is not None:
            return float(self.fog[1] / self._eye_depth.min())
        c, b = self.attenuation.min(), self.backscatter.min()
        if c <= 0 or b <= 0:
            return 1e6  # clear water in some channel: everything stays visible
        return float(max(np.log(510.0) / c, np.log(510.0 * max(self.water_rgb.max(), 1e-6)) / b, 1e-3))

    def reseed(self, seed: int | None) -> None:
        self.rng = np.random.default_rng(seed)

    def cast(self, data: mujoco.MjData) -> np.ndarray:
        """Cast the rays from the camera's current pose; returns `geom_ids` [H, W] (-1 where nothing is hit).

        With the flat scene, planes are met in closed form and only the rays that may reach a solid in view
        before them go to mj_multiRay; without it, every ray goes to mj_multiRay on the full model."""
        kernels.merge(self._ray_idx, self._cast_rays(data), *self._merge_args)
        return self.geom_ids

    def _cast_rays(self, data: mujoco.MjData) -> int:
        """A cast up to the merge of the solids' hits (`raycast_kernels.merge`); returns the rays cast into
        the flat scene."""
        pnt, rot, xpos, xmat, _ = self._views(data)
        flat = self.flat
        if flat is None:
            np.matmul(self._dirs_cam, rot.T, out=self._vec)
            mujoco.mj_multiRay(
                self.model, data, pnt, self._vec.reshape(-1), self.geomgroup, self.flg_static,
                self.exclude_body_id, self._geomid, self._dist, self._normal.reshape(-1), self._geomid.size,
                self._direct_cutoff,
            )  # fmt: skip
            return 0
        _, k = kernels.prepare(self._dirs_cam, rot, pnt, xpos, xmat, *self._prepare_args)
        if k:
            views = self._sub_views.get(k)
            if views is None:  # mj_multiRay wants arrays of exactly k rays: views made once per k
                views = (self._sub_vec[:k].reshape(-1), self._sub_geom[:k], self._sub_dist[:k],
                         self._sub_normal[:k].reshape(-1))  # fmt: skip
                self._sub_views[k] = views
            vec, geom, dist, normal = views
            mujoco.mj_multiRay(
                flat.model,
                flat.data,
                pnt,
                vec,
                flat.geomgroup,
                True,
                -1,
                geom,
                dist,
                normal,
                k,
                self.max_distance,
            )
        return k

    def _views(self, data: mujoco.MjData) -> tuple:
        """data's camera position and rotation, geom_xpos, geom_xmat and light_xdir, as numpy views made once
        per MjData (each attribute access would make a new view; the memory does not move)."""
        if data is not self._data:
            cam = self.cam_id
            self._data_views = (data.cam_xpos[cam], data.cam_xmat[cam].reshape(3, 3), data.geom_xpos,
                                data.geom_xmat, data.light_xdir)  # fmt: skip
            self._data = data
        return self._data_views

    def light_direction(self, data: mujoco.MjData) -> np.ndarray:
        """World direction the light travels: the given one, else the model's first directional light."""
        if self._light_dir is not None:
            return self._light_dir
        if self._light_id >= 0:
            return _unit(data.light_xdir[self._light_id])
        return np.array([0.0, 0.0, -1.0])

    def render(self, data: mujoco.MjData, out: np.ndarray | None = None) -> np.ndarray:
        """Cast and shade; returns a uint8 [H, W, 3] image (written into `out`, C-contiguous, when given)."""
        shape = (self.height, self.width, 3)
        if out is not None and (out.shape != shape or out.dtype != np.uint8 or not out.flags.c_contiguous):
            raise ValueError(f"raycast render: out must be C-contiguous uint8 {shape}")
        image = np.empty(shape, dtype=np.uint8) if out is None else out
        k = self._cast_rays(data)
        if self._light_moves:
            np.negative(self.light_direction(data), out=self._fixed_towards[0])
        noise = self._no_noise
        if self.noise_std > 0.0:
            noise = self.rng.normal(0.0, 255.0 * self.noise_std, size=(3, self._dist.size)).astype(np.float32)
        pnt, rot, xpos, xmat, light_xdir = self._views(data)
        kernels.shade(
            self._ray_idx, k, *self._merge_args, *self._shade_args, pnt, rot, xpos, xmat, light_xdir, noise,
            image.reshape(-1, 3),
        )  # fmt: skip
        return image


def _rgb(value, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64).reshape(-1)
    if arr.size == 1:
        arr = np.repeat(arr, 3)
    if arr.size != 3 or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ConfigError(f"raycast camera: {name} must be one or three non-negative numbers, got {value!r}")
    return arr


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64).reshape(3)
    norm = np.linalg.norm(v)
    if norm == 0:
        raise ConfigError("raycast camera: light_dir must be a non-zero 3-vector")
    return v / norm


def _first_directional_light(model: mujoco.MjModel) -> int:
    for i in range(model.nlight):
        if int(model.light_type[i]) == int(mujoco.mjtLightType.mjLIGHT_DIRECTIONAL):
            return i
    return -1
