"""What a ray-cast camera looks through and at: its rays and frustum, and the solids it can hit, copied once
into a private one-body MuJoCo model (`FlatScene`)."""

from __future__ import annotations

import warnings

import mujoco
import numpy as np


def camera_ray_directions(height: int, width: int, fovy_deg: float) -> np.ndarray:
    """Unit ray directions [H*W, 3] in the camera frame, row-major from the top-left pixel.

    MuJoCo cameras look along -z with y up and x to the right; fovy is the vertical field of view and the
    horizontal half-extent is tan(fovy/2) * W/H, as in mjv's frustum. Rays go through pixel centres.
    """
    half = np.tan(np.deg2rad(fovy_deg) / 2.0)
    x = (2.0 * (np.arange(width) + 0.5) / width - 1.0) * half * (width / height)
    y = (1.0 - 2.0 * (np.arange(height) + 0.5) / height) * half
    xx, yy = np.meshgrid(x, y)
    dirs = np.stack([xx, yy, -np.ones_like(xx)], axis=-1).reshape(-1, 3)
    return dirs / np.linalg.norm(dirs, axis=1, keepdims=True)


def frustum_planes(height: int, width: int, fovy_deg: float) -> np.ndarray:
    """Inward unit normals [4, 3] of the view frustum's side planes in the camera frame (apex at the camera).

    A point q is in view when n . q >= 0 for all four: |q_y| <= -q_z tan(fovy/2), |q_x| <= -q_z tan(fovy/2) W/H."""
    tv = np.tan(np.deg2rad(fovy_deg) / 2.0)
    th = tv * width / height
    n = np.array([[0.0, -1.0, -tv], [0.0, 1.0, -tv], [-1.0, 0.0, -th], [1.0, 0.0, -th]])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


_FLAT_TYPES = {
    int(t)
    for t in (
        mujoco.mjtGeom.mjGEOM_PLANE,
        mujoco.mjtGeom.mjGEOM_SPHERE,
        mujoco.mjtGeom.mjGEOM_CAPSULE,
        mujoco.mjtGeom.mjGEOM_ELLIPSOID,
        mujoco.mjtGeom.mjGEOM_CYLINDER,
        mujoco.mjtGeom.mjGEOM_BOX,
    )
}


def ray_visible_geoms(model: mujoco.MjModel, geomgroup, flg_static: bool, bodyexclude: int) -> np.ndarray:
    """Ids of the geoms mj_multiRay may hit with these arguments (its ray_eliminate rule)."""
    keep = model.geom_bodyid != bodyexclude
    mat = model.geom_matid
    alpha = model.geom_rgba[:, 3].copy()
    alpha[mat >= 0] = model.mat_rgba[mat[mat >= 0], 3]
    keep &= alpha != 0
    if not flg_static:
        keep &= model.body_weldid[model.geom_bodyid] != 0
    if geomgroup is not None:
        keep &= np.asarray(geomgroup, dtype=bool)[np.clip(model.geom_group, 0, mujoco.mjNGROUP - 1)]
    return np.flatnonzero(keep).astype(np.int32)


def flat_copy_works(version: str) -> bool:
    """Whether FlatScene's per-cast edits of its compiled copy are tested in this MuJoCo: 3.x to 4.2. Up to 4.1
    mj_multiRay visits a body's first body_geomnum geoms; 4.2 visits every geom, so the rows not kept are also
    put in a group no cast includes (before that, 4.2.0 hit stale rows: a mount in view 0 of 88 pixels)."""
    major, minor = (int(x) for x in version.split(".")[:2])
    return (major, minor) < (4, 3)


class FlatScene:
    """The solids a camera can hit, copied once into a private one-body model; the ones in view are set per cast.

    mj_multiRay tests every body's bounding sphere for every ray (~6 ns per body per ray: a pipe of 50 capsule
    bodies costs more than the rays themselves) and then every geom of a body it enters (~3 ns each). Here all
    solids sit in the world body, and before each cast only those whose bounding sphere meets the camera's
    view frustum within the cutoff, and that some ray may meet, are kept: `raycast_kernels.prepare` picks
    them, copies their world poses, and when the set changes puts their rows (type, size, bounding box,
    radius) first and cuts the world body's geom count to them. No ray leaves the frustum, so the hits equal
    mj_multiRay on the full model (tested). An infinite plane in group 5 (never cast against, never kept)
    holds the world body's bounding box unbounded. Planes are not copied: the camera meets them in closed
    form.
    """

    def __init__(self, model: mujoco.MjModel, geom_ids: np.ndarray):
        spec = mujoco.MjSpec()
        for g in geom_ids:
            spec.worldbody.add_geom(
                type=mujoco.mjtGeom(int(model.geom_type[g])), size=model.geom_size[g].copy(), group=0
            )  # contype stays 1: MuJoCo builds the bounding volumes that mj_multiRay culls with only then
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 1.0], group=5)
        self.model = m = spec.compile()
        self.data = mujoco.MjData(m)
        self.geom_ids = np.asarray(geom_ids, dtype=np.int32)
        n = len(self.geom_ids)
        m.geom_rbound[n] = 1e10  # the holder plane is infinite: never culled
        self._rows = {
            k: getattr(m, k)[:n].copy() for k in ("geom_type", "geom_size", "geom_aabb", "geom_rbound")
        }
        self.radius = self._rows["geom_rbound"].copy()
        self.aabb = np.ascontiguousarray(model.geom_aabb[self.geom_ids], dtype=np.float64)
        self.to_full = np.full(n + 1, -1, dtype=np.int32)  # private id -> model id; a miss (-1) stays -1
        self.last_keep = np.full(n + 1, -1, dtype=np.int64)  # the kept rows, then their count (-1: none yet)
        self.geomgroup = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)  # rows not kept: kernels.FLAT_OFF_GROUP

    @staticmethod
    def supports(model: mujoco.MjModel, geom_ids: np.ndarray) -> bool:
        if not flat_copy_works(mujoco.__version__):
            warnings.warn(
                f"mujoco {mujoco.__version__}: the ray-cast camera's private scene copy is tested only up to "
                "4.2, so every ray goes to mj_multiRay on the full model (slower)",
                stacklevel=3,
            )
            return False
        return all(int(t) in _FLAT_TYPES for t in model.geom_type[geom_ids])

    def kernel_args(self) -> tuple:
        """What `raycast_kernels.prepare` writes the kept solids' poses and rows into, after `keep`."""
        m = self.model
        rows = [self._rows[k] for k in ("geom_type", "geom_size", "geom_aabb", "geom_rbound")]
        flat = (m.geom_type, m.geom_size, m.geom_aabb, m.geom_rbound, m.body_geomnum, m.geom_group)
        return (self.data.geom_xpos, self.data.geom_xmat, self.last_keep, *rows, *flat, self.to_full)
