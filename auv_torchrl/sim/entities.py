"""Composer entities: the Seabed arena (murky water look), the Pipeline (capsule chain) and the AUV."""

from __future__ import annotations

import math

import numpy as np
from dm_control import composer, mjcf

WATER_RGB = (0.06, 0.22, 0.26)
SAND_RGB = (0.42, 0.38, 0.26)
PIPE_RGB = (0.85, 0.55, 0.12)
AUV_RGB = (0.9, 0.9, 0.15)
PATCH_TILE = 4.0  # m: one period of the sand checker texture (2 m squares)
PATCH_K = 7  # tiles per side of a camera's floor patch (28 m: beyond the fog's reach)
MAX_PATCHES = 3  # geom groups 3, 4, 5


class Seabed(composer.Arena):
    """Flat seabed at z = 0 in murky water: fog from fog_start to fog_end, flat water-coloured background."""

    def _build(
        self,
        size: float = 200.0,
        fog_start: float = 3.0,
        fog_end: float = 15.0,
        offscreen: tuple[int, int] = (64, 64),
        n_patches: int = 0,
        name: str = "seabed",
    ):
        super()._build(name=name)
        root = self.mjcf_model  # the root Arena._build made
        root.option.gravity = (0.0, 0.0, 0.0)  # neutral buoyancy: weight and buoyancy cancel (docs/SIM.md)
        root.option.integrator = "implicitfast"
        root.statistic.extent = 1.0  # znear, zfar and fog distances are in units of extent: metres here
        root.statistic.center = (0.0, 0.0, 0.0)
        vis = root.visual
        vis.__getattr__("global").offwidth = int(offscreen[0])
        vis.__getattr__("global").offheight = int(offscreen[1])
        vis.quality.shadowsize = 0
        vis.quality.offsamples = 0
        vis.quality.numslices = 8
        vis.quality.numstacks = 4
        vis.quality.numquads = 1
        vis.map.fogstart = fog_start
        vis.map.fogend = fog_end
        vis.map.znear = 0.05
        vis.map.zfar = 4.0 * fog_end
        vis.rgba.fog = (*WATER_RGB, 1.0)
        vis.rgba.haze = (*WATER_RGB, 1.0)
        vis.headlight.ambient = (0.45, 0.45, 0.45)
        vis.headlight.diffuse = (0.45, 0.45, 0.45)
        vis.headlight.specular = (0.0, 0.0, 0.0)
        root.asset.add(
            "texture",
            name="water",
            type="skybox",
            builtin="flat",
            rgb1=WATER_RGB,
            rgb2=WATER_RGB,
            width=8,
            height=8,
        )
        root.asset.add(
            "texture",
            name="sand",
            type="2d",
            builtin="checker",
            rgb1=SAND_RGB,
            rgb2=tuple(0.85 * c for c in SAND_RGB),
            width=64,
            height=64,
        )
        root.asset.add(
            "material", name="sand", texture="sand", texrepeat=(size / 2, size / 2), reflectance=0.0
        )
        self.floor = root.worldbody.add(
            "geom",
            name="floor",
            type="plane",
            size=(size, size, 0.1),
            material="sand",
            contype=1,
            conaffinity=1,
            group=2,
        )
        # The AUV cameras do not see the plane (llvmpipe draws it as a fine grid, slowly) but a patch
        # of PATCH_K x PATCH_K box tiles each that follows the camera, snapped to the texture period so the
        # sand stays put in the world (per-vertex fog needs vertices every few metres). Patch i is in geom
        # group 3 + i and only camera i shows that group.
        root.asset.add("material", name="sand_tile", texture="sand", texrepeat=(1, 1), reflectance=0.0)
        self.patches = []
        half = 0.5 * PATCH_TILE
        for i in range(n_patches):
            body = root.worldbody.add("body", name=f"floor_patch{i}", mocap=True, pos=(0, 0, 0))
            for a in range(PATCH_K):
                for b in range(PATCH_K):
                    body.add(
                        "geom",
                        type="box",
                        size=(half, half, 0.01),
                        pos=(
                            (a - (PATCH_K - 1) / 2) * PATCH_TILE,
                            (b - (PATCH_K - 1) / 2) * PATCH_TILE,
                            -0.01,
                        ),
                        material="sand_tile",
                        contype=0,
                        conaffinity=0,
                        group=3 + i,
                        mass=0,
                    )
            self.patches.append(body)
        root.worldbody.add(
            "light",
            name="sun",
            pos=(0, 0, 50),
            dir=(0, 0, -1),
            directional=True,
            diffuse=(0.3, 0.3, 0.3),
            castshadow=False,
        )
        self.overview = root.worldbody.add(
            "camera", name="overview", pos=(-15.0, 0.0, 20.0), xyaxes=(0, -1, 0, 0.8, 0, 0.6), fovy=60
        )


class Pipeline(composer.Entity):
    """A chain of `n` static capsules of diameter `diameter`; `place(physics, route)` lays it along a route."""

    def _build(self, n_segments: int, segment_length: float, diameter: float, name: str = "pipeline"):
        self._mjcf_root = mjcf.RootElement(model=name)
        self.segment_length = float(segment_length)
        self.radius = 0.5 * float(diameter)
        self.segments = []
        half = 0.5 * self.segment_length
        for i in range(n_segments):
            body = self._mjcf_root.worldbody.add(
                "body", name=f"seg{i}", pos=(i * segment_length + half, 0, 0)
            )
            body.add(
                "geom",
                name=f"pipe{i}",
                type="capsule",
                size=(self.radius, half),
                quat=(math.cos(math.pi / 4), 0, math.sin(math.pi / 4), 0),  # capsule axis z -> x
                rgba=(*PIPE_RGB, 1.0),
                contype=1,
                conaffinity=1,
            )
            self.segments.append(body)

    @property
    def mjcf_model(self):
        return self._mjcf_root

    def place(self, physics, route) -> None:
        """Move the (static) segment bodies onto the route: segment i spans arc length [i L, (i + 1) L]."""
        n = len(self.segments)
        s0 = np.arange(n) * self.segment_length
        a = route.point_at(s0)
        b = route.point_at(np.minimum(s0 + self.segment_length, route.length))
        mid = 0.5 * (a + b)
        d = b - a
        yaw = np.arctan2(d[:, 1], d[:, 0])
        pos = np.column_stack([mid, np.full(n, self.radius)])
        quat = np.column_stack([np.cos(yaw / 2), np.zeros(n), np.zeros(n), np.sin(yaw / 2)])
        bound = physics.bind(self.segments)
        bound.pos = pos
        bound.quat = quat


class AUV(composer.Entity):
    """Torpedo hull (capsule along body x), tail fins, and a camera in the nose looking forward and down
    (`pitch_deg` below the body's forward axis), rolled by `roll_deg` about it (+ towards the body's left).

    The body origin is its centre of mass; its inertia is that of a solid cylinder of the given mass."""

    def _build(
        self,
        length: float,
        diameter: float,
        mass: float,
        fovy: float,
        pitch_deg: float,
        name: str = "auv",
        roll_deg: float = 0.0,
    ):
        self._mjcf_root = mjcf.RootElement(model=name)
        r = 0.5 * diameter
        half = 0.5 * length - r
        ixx = 0.5 * mass * r * r
        iyy = mass * (3 * r * r + length * length) / 12.0
        body = self._mjcf_root.worldbody
        self.body = self._mjcf_root.worldbody.add("body", name="hull_body")
        self.body.add("inertial", pos=(0, 0, 0), mass=mass, diaginertia=(ixx, iyy, iyy))
        self.hull = self.body.add(
            "geom",
            name="hull",
            type="capsule",
            fromto=(-half, 0, 0, half, 0, 0),
            size=(r,),
            rgba=(*AUV_RGB, 1.0),
            contype=1,
            conaffinity=1,
            mass=0,
        )
        for k, (dy, dz) in enumerate([(1, 0), (-1, 0), (0, 1), (0, -1)]):
            self.body.add(
                "geom",
                name=f"fin{k}",
                type="box",
                contype=0,
                conaffinity=0,
                mass=0,
                pos=(-half, dy * 1.6 * r, dz * 1.6 * r),
                size=(0.12, 0.01 + 0.6 * r * abs(dy), 0.01 + 0.6 * r * abs(dz)),
                rgba=(0.2, 0.2, 0.2, 1.0),
            )
        p, b = math.radians(pitch_deg), math.radians(roll_deg)
        cb, sb = math.cos(b), math.sin(b)
        # MuJoCo cameras look along their -z; x right and y up in the image. Unrolled: x = (0, -1, 0),
        # y = (sin p, 0, cos p), looking along (cos p, 0, -sin p); the roll turns both about the body's x axis.
        self.camera = self.body.add(
            "camera",
            name="cam",
            pos=(half + r + 0.02, 0, 0),
            xyaxes=(0, -cb, -sb, math.sin(p), -math.cos(p) * sb, math.cos(p) * cb),
            fovy=fovy,
        )
        del body

    @property
    def mjcf_model(self):
        return self._mjcf_root
