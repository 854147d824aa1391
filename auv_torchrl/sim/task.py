"""PipelineTask: N AUVs follow a seabed pipeline in a current field (dm_control composer).

Definitions (docs/SIM.md): for AUV i with lateral offset o_i (+ left of the pipe, looking along the route),
- lateral_error = signed horizontal distance from the pipe centreline (+ left) minus o_i: + left of its track;
- vertical_error = (z - pipe top) - standoff: + above the standoff; vertical distance = z - pipe top;
- progress = arc length of the closest centreline point / route length, clipped to [0, 1];
  route_fraction = the same, clipped to at most 1 only (< 0 behind the start: the shaped reward's progress term);
- path_heading = route tangent direction at that point (rad, from east, counter-clockwise);
- target = route end + o_i * left normal there, standoff above the pipe top.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np
from dm_control import composer
from dm_control.composer.observation import observable
from dm_env import specs
from numba import njit

from auv_torchrl.sim.camera.render import CameraSet
from auv_torchrl.sim.entities import AUV, MAX_PATCHES, PATCH_TILE, Pipeline, Seabed
from auv_torchrl.sim.hydro import Hydrodynamics, apply_wrench
from auv_torchrl.sim.reward import RewardFn
from auv_torchrl.sim.route import make_route

STATUS_KEYS = (
    "terminated",
    "truncated",
    "success",
    "collision",
    "lost",
    "vertical_error",
    "lateral_error",
    "progress",
    "pipe_in_view",
    "path_heading",
    "alive",
    "distance_to_target",
    "route_fraction",
)


def _euler(R: np.ndarray) -> np.ndarray:
    """(roll, pitch, yaw) [N, 3], z-y-x convention, from world-from-body rotations R [N, 3, 3]."""
    roll = np.arctan2(R[:, 2, 1], R[:, 2, 2])
    pitch = -np.arcsin(np.clip(R[:, 2, 0], -1.0, 1.0))
    yaw = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    return np.stack([roll, pitch, yaw], -1)


# the status rows _status_rows writes: flags (bool) and values (float64); a done AUV keeps the values it had
# when it stopped, and its flags. Two more flag rows follow FLAG_KEYS': this step's terminations and truncations.
FLAG_KEYS = ("terminated", "truncated", "success", "collision", "lost", "alive")
FLOAT_KEYS = (
    "vertical_error",
    "lateral_error",
    "progress",
    "path_heading",
    "distance_to_target",
    "route_fraction",
)


@njit(cache=True, nogil=True)
def _status_rows(
    pos, targets, offsets, s, lat, heading, length, pipe_top, limits, live, collided, first, timeout, prev_flags,
    prev_floats, has_prev, flags, floats,
):  # fmt: skip
    """Each AUV's status after a step into flags [8, N] (FLAG_KEYS, then this step's terminated and truncated)
    and floats [6, N] (FLOAT_KEYS), from its position [N, 3] and its projection on the route (s, lat, heading);
    limits: standoff, success_radius, max_lateral, min_vertical, max_vertical. The numpy form's operations
    element by element (np.clip and np.linalg.norm's included), so states, rewards and status are bit-identical
    to it."""
    standoff, radius, max_lat, min_vert, max_vert = limits[0], limits[1], limits[2], limits[3], limits[4]
    for i in range(len(live)):
        frac = s[i] / length
        vertical = pos[i, 2] - pipe_top
        d0, d1, d2 = pos[i, 0] - targets[i, 0], pos[i, 1] - targets[i, 1], pos[i, 2] - targets[i, 2]
        dist = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        clipped = frac if frac > 0.0 else 0.0
        vals = (
            vertical - standoff,
            lat[i] - offsets[i],
            clipped if clipped < 1.0 else 1.0,
            heading[i],
            dist,
            frac if frac <= 1.0 else 1.0,
        )
        on = live[i]
        collision = collided[i] and on and not first
        success = dist < radius and on and not collision
        lost = abs(vals[1]) > max_lat or vertical < min_vert or vertical > max_vert
        lost = lost and on and not collision and not success
        term = success or collision or lost
        events = (term, on and not term and timeout, success, collision, lost)
        for k in range(5):
            flags[k, i] = events[k] or (has_prev and prev_flags[k, i] and not on)
        flags[5, i], flags[6, i], flags[7, i] = on, term, events[1]
        for k in range(6):
            floats[k, i] = vals[k] if on or not has_prev else prev_floats[k, i]


class PipelineTask(composer.Task):
    def __init__(self, cfg, field):
        self.cfg = cfg
        self.field = field
        self.n = int(cfg.n_agents)
        self.offsets = np.asarray(cfg.offsets, dtype=np.float64)
        t = cfg.thresholds
        self._limits = np.array(
            [cfg.standoff, t.success_radius, t.max_lateral, t.min_vertical, t.max_vertical]
        )
        self.size = int(cfg.camera.size)
        pcfg = cfg.pipeline
        n_seg = int(math.ceil(pcfg.length / pcfg.segment_length))
        self.pipe_top = float(pcfg.diameter)
        self._arena = Seabed(
            size=max(200.0, 2.5 * pcfg.length),
            fog_start=cfg.camera.fog_start,
            fog_end=cfg.camera.fog_end,
            offscreen=(self.size, self.size),
            n_patches=min(self.n, MAX_PATCHES) if cfg.camera.backend == "opengl" else 0,
        )
        self.pipeline = Pipeline(n_seg, pcfg.segment_length, pcfg.diameter)
        self._arena.attach(self.pipeline)
        self.auvs = []
        for i in range(self.n):
            auv = AUV(
                length=cfg.auv.length,
                diameter=cfg.auv.diameter,
                mass=cfg.auv.mass,
                fovy=cfg.camera.fovy,
                pitch_deg=cfg.camera.pitch_deg,
                name=f"auv_{i}",
                # aimed: the view's centre line meets the seabed under the pipe's top ~2 m ahead when on track
                roll_deg=math.degrees(math.atan2(-self.offsets[i], cfg.standoff))
                if cfg.camera.aim_at_pipe
                else 0.0,
            )
            self._arena.add_free_entity(auv)
            self.auvs.append(auv)
        self.camera_names = [f"auv_{i}/cam" for i in range(self.n)]
        self.hydro = Hydrodynamics(cfg.auv)
        self.reward_fn = RewardFn(cfg)
        self.set_timesteps(control_timestep=cfg.control_dt, physics_timestep=cfg.physics_dt)
        self._n_sub = int(round(cfg.control_dt / cfg.physics_dt))
        self.route = None
        self._route_fixed = None
        if pcfg.route_seed is not None:
            self._route_fixed = self._make_route(np.random.default_rng(int(pcfg.route_seed)))
        self._cams = None
        self._bound = None
        self._obs = {}
        self._status = {}
        self._rows = None  # the status rows of the last step (_status_rows)
        self._task_observables = {}
        for key in ("pixels", "current", "position", "pose"):
            obs = observable.Generic(lambda physics, k=key: self._observation(physics, k))
            obs.enabled = True
            self._task_observables[key] = obs

    # ---- composer API ----------------------------------------------------------------------------
    @property
    def root_entity(self):
        return self._arena

    @property
    def task_observables(self):
        return self._task_observables

    def action_spec(self, physics):
        return specs.BoundedArray((self.n,), np.int64, 0, 5, name="action")

    def get_reward_spec(self):
        return specs.Array((self.n,), np.float64, name="reward")

    def get_discount_spec(self):
        return specs.BoundedArray((), np.float64, 0.0, 1.0, name="discount")

    def _make_route(self, rng):
        p = self.cfg.pipeline
        return make_route(p.length, p.n_bends, p.min_bend_deg, p.max_bend_deg, p.bend_radius, rng)

    def _cache(self, physics):
        """Raw index arrays into MjData for the hot loop (rebuilt if the physics was recompiled)."""
        if self._bound is not None and self._bound[0] is physics.data.ptr:
            return
        model = physics.model
        body_ids = np.array([physics.bind(a.body).element_id for a in self.auvs])
        jnt = [int(model.body_jntadr[model.body_parentid[b]]) for b in body_ids]
        qadr = np.array([model.jnt_qposadr[j] for j in jnt])
        vadr = np.array([model.jnt_dofadr[j] for j in jnt])
        geom_owner = np.full(model.ngeom, -1, dtype=np.int64)
        for i, a in enumerate(self.auvs):
            geom_owner[physics.bind(a.hull).element_id] = i
        qadr, vadr = qadr.astype(np.int64), vadr.astype(np.int64)
        self._adr = (qadr, vadr, qadr[:, None] + np.arange(3))  # for the compiled substep
        self._bound = (
            physics.data.ptr,
            body_ids,
            qadr[:, None] + np.arange(7),
            vadr[:, None] + np.arange(6),
            geom_owner,
        )
        cam_ids = np.array([physics.model.name2id(name, "camera") for name in self.camera_names])
        if self._cams is not None:
            self._cams.close()
        patch_ids = [physics.bind(b).mocapid for b in self._arena.patches]
        self._cams = CameraSet(
            physics, self.cfg.camera, self.camera_names, cam_ids, body_ids, patch_ids, PATCH_TILE
        )

    def initialize_episode(self, physics, random_state):
        self._cache(physics)
        rng = np.random.default_rng(random_state.randint(2**31 - 1, size=4))
        self.route = self._route_fixed if self._route_fixed is not None else self._make_route(rng)
        self.pipeline.place(physics, self.route)
        a = self.cfg.auv
        _, body_ids, qidx, vidx, _ = self._bound
        data = physics.data.ptr
        h0 = float(self.route.heading_at(0.0))
        z0 = self.pipe_top + self.cfg.standoff
        start = np.array([self.route.offset_point(0.0, o) for o in self.offsets])
        jit = rng.uniform(-a.start_jitter, a.start_jitter, size=(self.n, 3))
        yaw = h0 + np.radians(rng.uniform(-a.start_yaw_jitter_deg, a.start_yaw_jitter_deg, size=self.n))
        qpos = np.zeros((self.n, 7))
        qpos[:, :2] = start + jit[:, :2]
        qpos[:, 2] = z0 + jit[:, 2]
        qpos[:, 3] = np.cos(yaw / 2)
        qpos[:, 6] = np.sin(yaw / 2)
        data.qpos[qidx] = qpos
        data.qvel[vidx] = 0.0
        data.xfrc_applied[:] = 0.0
        end = self.route.length
        self.targets = np.array([[*self.route.offset_point(end, o), z0] for o in self.offsets])
        self.field.start_episode(np.random.default_rng(rng.integers(2**63)))
        self.done = np.zeros(self.n, dtype=bool)
        self.frozen = qpos.copy()
        self.collided = np.zeros(self.n, dtype=bool)
        self.step_count = 0
        self.action = np.full(self.n, -1, dtype=np.int64)
        self._obs = {}
        self._pixels = np.zeros((self.n, self.size, self.size, 3), dtype=np.uint8)
        self._status = {}

    def before_step(self, physics, action, random_state):
        act = np.asarray(action, dtype=np.int64).reshape(self.n)
        if np.any((act < -1) | (act > 5)):
            raise ValueError(f"actions must be integers in 0..5 (see auv_torchrl.sim.ACTIONS), got {act}")
        self.action = act

    def before_substep(self, physics, action, random_state):
        body_ids = self._bound[1]
        qadr, vadr, pos_idx = self._adr
        data = physics.data.ptr
        cur = self.field.velocity(float(data.time), data.qpos[pos_idx])
        h = self.hydro
        apply_wrench(
            data.qpos, data.qvel, data.xmat, data.xfrc_applied, qadr, vadr, body_ids, cur, self.action,
            self.done, self.frozen, h.coef, h.action_force,
        )  # fmt: skip

    def after_substep(self, physics, random_state):
        data = physics.data.ptr
        if data.ncon:
            owner = self._bound[4]
            g = data.contact.geom[: data.ncon]
            hit = owner[g[owner[g].max(1) >= 0].ravel()]
            hit = hit[hit >= 0]
            self.collided[hit] = True

    def after_step(self, physics, random_state):
        self.step_count += 1
        self._update_status(physics)

    def _kinematics(self, physics):
        data = physics.data.ptr
        pos = data.qpos[self._adr[2]]  # a new array
        R = data.xmat[self._bound[1]].reshape(self.n, 3, 3)
        return pos, R

    def _update_status(self, physics, first=False):
        pos, R = self._kinematics(physics)
        data = physics.data.ptr
        s, lat, heading = self.route.project(pos[:, :2])
        live = ~self.done
        prev = self._status
        flags, floats = (
            np.empty((len(FLAG_KEYS) + 2, self.n), dtype=np.bool_),
            np.empty((len(FLOAT_KEYS), self.n)),
        )
        prev_flags, prev_floats = self._rows if prev else (flags, floats)
        timeout = self.step_count >= self.cfg.max_steps
        _status_rows(
            pos, self.targets, self.offsets, s, lat, heading, self.route.length, self.pipe_top, self._limits,
            live, self.collided, first, timeout, prev_flags, prev_floats, bool(prev), flags, floats,
        )  # fmt: skip
        self._rows = (flags, floats)
        status = dict(zip(FLAG_KEYS, flags[:6], strict=True)) | dict(zip(FLOAT_KEYS, floats, strict=True))
        terminated, truncated = flags[6], flags[7]
        cur = self.field.velocity(float(data.time), pos)
        pose = _euler(R)
        if prev:
            cur = np.where(live[:, None], cur, self._obs["current"])
            pose = np.where(live[:, None], pose, self._obs["pose"])
            pos = np.where(live[:, None], pos, self._obs["position"])
        in_view = self._cams.pipe_in_view(physics, self.route, self.pipe_top)
        status["pipe_in_view"] = np.where(live, in_view, prev["pipe_in_view"]) if prev else in_view
        self.reward = self.reward_fn(status, prev, live, first)
        self._status = status
        self._obs = {"current": cur, "position": pos, "pose": pose}
        self._render_live = live.copy()
        self._pixels_fresh = False
        self.done = self.done | terminated | truncated
        stopped = self.done & live
        if stopped.any():
            self.frozen[stopped] = data.qpos[self._bound[2][stopped]]

    def _observation(self, physics, key):
        if self.route is None:  # spec probe before the first episode
            return (
                np.zeros((self.n, self.size, self.size, 3), np.uint8)
                if key == "pixels"
                else np.zeros((self.n, 3))
            )
        if not self._status:
            self._update_status(physics, first=True)
        if key == "pixels":
            if not self._pixels_fresh:
                self._cams.render(physics, self._pixels, self._render_live)
                self._pixels_fresh = True
            return self._pixels
        return self._obs[key]

    def get_reward(self, physics):
        return self.reward

    def get_discount(self, physics):
        return 0.0 if bool(self._status["terminated"].all()) else 1.0

    def should_terminate_episode(self, physics):
        return bool(self.done.all())

    def close(self) -> None:
        """Free the cameras' GL contexts (the composer env does not know about them)."""
        if self._cams is not None:
            self._cams.close()
            self._cams = None
        self._bound = None

    def status(self) -> dict[str, np.ndarray]:
        """Per-AUV arrays [N] of the last step (or of the reset), copies: see STATUS_KEYS and docs/SIM.md."""
        return {k: np.array(v, copy=True) for k, v in self._status.items()}

    def status_view(self) -> Mapping[str, np.ndarray]:
        """`status()` without the copies, for the env's hot path: a read-only mapping of the task's own arrays.

        The task writes new arrays at each step and reset and never changes these, so they keep the values of
        the step they were read at; callers must not write into them."""
        return MappingProxyType(self._status)

    def render_cameras(self, physics, out: np.ndarray | None = None, which: np.ndarray | None = None):
        """Render the AUVs' cameras (every one, or those where `which` [N] is True) now, into `out`
        [N, H, W, 3] uint8 (a new array if None), and return it. The observation's pixels are not touched."""
        if out is None:
            out = np.zeros((self.n, self.size, self.size, 3), dtype=np.uint8)
        self._cams.render(physics, out, np.ones(self.n, bool) if which is None else which)
        return out

    def render_overview(self, physics, height: int = 240, width: int = 320) -> np.ndarray:
        """A chase view of the formation (fog off), uint8 [H, W, 3]: behind the AUVs' mean position,
        looking along their mean path heading (for report videos)."""
        pos = self._obs.get("position")
        centre = np.zeros(3) if pos is None else pos.mean(0)
        heading = float(np.mean(self._status.get("path_heading", np.zeros(1))))
        return self._cams.render_overview(physics, height, width, centre, math.degrees(heading))
