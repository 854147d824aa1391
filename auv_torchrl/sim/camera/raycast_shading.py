"""What a ray-cast hit looks like before the water: geom colours as MuJoCo's renderer picks them, the plane
textures sampled at the hit points, and MuJoCo's directional lights (used by `auv_torchrl.sim.camera.raycast`)."""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from auv_torchrl.errors import ConfigError

_MJ_DEFAULT_RGBA = np.array([0.5, 0.5, 0.5, 1.0], dtype=np.float32)


def geom_colours(model: mujoco.MjModel) -> np.ndarray:
    """Linear RGB [ngeom + 1, 3] per geom as MuJoCo's renderer picks it; the extra last row (misses) is 0.

    A geom with a material and the default geom rgba takes the material's rgba (mjv's rule); a material
    with an RGB texture is modulated by the texture's mean colour (a flat stand-in for the texture).
    """
    out = np.zeros((model.ngeom + 1, 3), dtype=np.float64)
    for g in range(model.ngeom):
        out[g] = _base_rgb(model, g)
        texels = _rgb_texels(model, int(model.geom_matid[g]))
        if texels is not None:
            out[g] *= texels.reshape(-1, 3).mean(axis=0) / 255.0
    return out


def _base_rgb(model: mujoco.MjModel, g: int) -> np.ndarray:
    rgba = np.asarray(model.geom_rgba[g], dtype=np.float32)
    mat = int(model.geom_matid[g])
    if mat >= 0 and np.array_equal(rgba, _MJ_DEFAULT_RGBA):
        rgba = np.asarray(model.mat_rgba[mat], dtype=np.float32)
    return rgba[:3].astype(np.float64)


def _rgb_texels(model: mujoco.MjModel, mat: int) -> np.ndarray | None:
    """The material's RGB texture as float [H, W, 3] in 0..255 (None: no material or no RGB texture)."""
    if mat < 0:
        return None
    texid = np.atleast_1d(model.mat_texid[mat])
    tex = int(texid[mujoco.mjtTextureRole.mjTEXROLE_RGB] if texid.size > 1 else texid[0])
    if tex < 0 or int(model.tex_nchannel[tex]) < 3:
        return None
    adr, nch = int(model.tex_adr[tex]), int(model.tex_nchannel[tex])
    h, w = int(model.tex_height[tex]), int(model.tex_width[tex])
    texels = np.asarray(model.tex_data[adr : adr + h * w * nch], dtype=np.float64)
    return texels.reshape(h, w, nch)[..., :3]


class _PlaneTexture(NamedTuple):
    geom: int  # the plane's geom id
    offset: int  # colour-table column of its first texel
    scale: np.ndarray  # [2]: (u, v) per metre of the plane's local (x, y)
    shift: np.ndarray  # [2]: (u, v) at the plane's centre
    size: np.ndarray  # [2]: (W, H) texels
    width: int  # W: texels per row


class PlaneTextures:
    """The 2D textures of the planes a camera can hit, sampled at the hit points as MuJoCo maps them.

    MuJoCo's OpenGL maps a plane of half-sizes (sx, sy) with `texrepeat` (rx, ry) (texuniform false) by
    u = (x + sx) rx / (2 sx) and v = (sy - y) ry / (2 sy) in the plane's frame, texel (row, col) =
    (floor(frac(v) H), floor(frac(u) W)) (matched to MuJoCo's renderer in tests). Samples are nearest-texel;
    OpenGL filters (so far texels blur to the mean there). Planes of size 0 or with texuniform keep the
    texture's mean colour. The texels are extra columns of the camera's colour table (`columns`, from
    `offset` on); `raycast_kernels.shade` samples them from `kernel_args`.
    """

    def __init__(self, model: mujoco.MjModel, geom_ids: np.ndarray, offset: int):
        self.entries = []
        self.miss = offset - 1  # the colour table's black column, for a miss (-1)
        cols = []
        for g in geom_ids:
            mat = int(model.geom_matid[g])
            if int(model.geom_type[g]) != int(mujoco.mjtGeom.mjGEOM_PLANE) or mat < 0:
                continue
            texels = _rgb_texels(model, mat)
            sx, sy = (float(v) for v in model.geom_size[g][:2])
            if texels is None or sx <= 0 or sy <= 0 or bool(model.mat_texuniform[mat]):
                continue
            h, w = texels.shape[:2]
            rx, ry = (float(v) for v in model.mat_texrepeat[mat])
            scale = np.array([rx / (2 * sx), -ry / (2 * sy)])  # (u, v) per metre of local (x, y)
            wh = np.array([w, h], dtype=np.float64)
            self.entries.append(_PlaneTexture(int(g), offset, scale, np.array([rx / 2, ry / 2]), wh, w))
            cols.append(texels.reshape(-1, 3) * _base_rgb(model, g))  # 0..255, row-major texels
            offset += h * w
        self.columns = np.concatenate(cols).T if cols else np.zeros((3, 0))

    def kernel_args(self) -> tuple:
        """The entries as arrays for `raycast_kernels.shade`: geom ids [T], (u, v) scale and shift per metre
        [T, 2], (W, H) [T, 2], W [T] and the first texel's colour-table column [T]."""
        e = self.entries
        return (
            np.array([t.geom for t in e], dtype=np.int64),
            np.array([t.scale for t in e], dtype=np.float64).reshape(-1, 2),
            np.array([t.shift for t in e], dtype=np.float64).reshape(-1, 2),
            np.array([t.size.ravel() for t in e], dtype=np.float64).reshape(-1, 2),
            np.array([t.width for t in e], dtype=np.int64),
            np.array([t.offset for t in e], dtype=np.int64),
        )


class MujocoLights:
    """MuJoCo's fixed-function lighting without specular terms: per channel, ambient (headlight + lights)
    plus each directional light's diffuse times max(0, n . -l); the headlight shines along the camera's view.

    Only directional lights are modelled: an active spot or point light raises ConfigError."""

    def __init__(self, model: mujoco.MjModel):
        head = model.vis.headlight
        ambient = np.zeros(3)
        diffuse = []
        self.headlight = bool(head.active)
        if self.headlight:
            ambient += np.asarray(head.ambient)
            diffuse.append(np.asarray(head.diffuse, dtype=np.float64))
        self.light_ids = []
        for i in range(model.nlight):
            if not model.light_active[i]:
                continue
            if int(model.light_type[i]) != int(mujoco.mjtLightType.mjLIGHT_DIRECTIONAL):
                raise ConfigError(
                    f"raycast camera: lighting='mujoco' models directional lights only; light {i} is not"
                )
            ambient += model.light_ambient[i]
            diffuse.append(np.asarray(model.light_diffuse[i], dtype=np.float64))
            self.light_ids.append(i)
        self.ambient = ambient.astype(np.float32)  # [3]
        self.diffuse = np.ascontiguousarray(np.array(diffuse, dtype=np.float32).reshape(-1, 3).T)  # [3, L]
