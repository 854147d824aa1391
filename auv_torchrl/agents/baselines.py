"""Baseline policies usable wherever a learned policy is: `random` and `los` (privileged guidance).

Both are TensorDictModules: they read the env's tensordict (any leading batch, agents dim [N]) and write
("agents", "action") one-hot [..., N, 6] (0 up, 1 down, 2 left, 3 right, 4 front, 5 back, body frame).
Module-level and picklable, so they run in collector / Evaluator worker processes.
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from auv_torchrl.envs import AUVPipelineEnv, unwrap_env
from auv_torchrl.errors import ConfigError

N_ACTIONS = 6
ACTION_KEY = ("agents", "action")
POSITION_KEY = ("agents", "observation", "position")
# action index by [axis, sign > 0]: axis 0 surge (back, front), 1 sway (right, left), 2 heave (down, up)
_ACTION_OF = np.array([[5, 4], [3, 2], [1, 0]])  # [axis, sign>0]


def _action_dtype(env) -> torch.dtype:
    if env is None:
        return torch.int64  # the env's one-hot action dtype
    spec = env.full_action_spec[ACTION_KEY] if ACTION_KEY in env.full_action_spec.keys(True) else None
    return spec.dtype if spec is not None else torch.int64


def _one_hot(index: np.ndarray, dtype: torch.dtype, device) -> torch.Tensor:
    out = torch.zeros((*index.shape, N_ACTIONS), dtype=dtype, device=device)
    out.scatter_(
        -1,
        torch.as_tensor(index, device=device).long().unsqueeze(-1),
        torch.ones((*index.shape, 1), dtype=dtype, device=device),
    )
    return out


class RandomPolicy(TensorDictModuleBase):
    """Uniform random moves, one per AUV per step, from its own seeded numpy generator."""

    def __init__(self, seed: int | None = None, dtype: torch.dtype = torch.int64):
        super().__init__()
        self.in_keys = [POSITION_KEY]
        self.out_keys = [ACTION_KEY]
        self.dtype = dtype
        self.rng = np.random.default_rng(seed)

    def reset(self, seed: int | None = None) -> None:
        if seed is not None:
            self.rng = np.random.default_rng(seed)

    def forward(self, td: TensorDictBase) -> TensorDictBase:
        pos = td.get(POSITION_KEY)
        index = self.rng.integers(0, N_ACTIONS, size=pos.shape[:-1])
        td.set(ACTION_KEY, _one_hot(index, self.dtype, pos.device))
        return td


class LOSPolicy(TensorDictModuleBase):
    """Integral line-of-sight guidance + current compensation + PID on the standoff, quantised to 6 moves.

    Privileged: it reads the route-relative errors the env exposes in ("agents", "info", ...) —
    lateral_error (+ left of the AUV's track), vertical_error (+ above standoff), path_heading — plus the
    AUV's yaw and the current at the AUV from its observation.

    Per AUV and step: ILOS course chi = path_heading - atan((e + sigma*y_int)/lookahead); a vertical speed
    from a PID on the standoff error; the ground velocity U*(cos chi, sin chi) + vz minus the current gives
    the water-relative velocity, turned into the body frame by yaw; per axis, the duty (share of steps a
    move is held) that balances the body's damping at that velocity, (lin |v| + quad v^2) / thrust, as in
    the sim's hydrodynamics. U is the largest speed whose duties fit one move per step
    (|surge| + |sway| + |heave| <= 1), and error diffusion (sigma-delta) picks the move each step so that the
    moves' time average follows that command. Integrator and residual state reset on `reset()`, on
    ("is_init") if the env has an InitTracker, and where an AUV's position jumps (a new episode).
    """

    def __init__(
        self,
        cruise_speed: float | None = None,
        sway_speed: float | None = None,
        heave_speed: float | None = None,
        linear_damping=None,
        quadratic_damping=None,
        control_dt: float | None = None,
        lookahead: float = 3.0,
        sigma: float = 0.3,
        kp_v: float = 0.8,
        ki_v: float = 0.05,
        kd_v: float = 0.4,
        y_int_max: float = 3.0,
        jump: float = 4.0,
        dtype: torch.dtype = torch.int64,
    ):
        super().__init__()
        self.in_keys = [
            ("agents", "info", "lateral_error"),
            ("agents", "info", "vertical_error"),
            ("agents", "info", "path_heading"),
            ("agents", "observation", "pose"),
            ("agents", "observation", "current"),
            POSITION_KEY,
        ]
        self.out_keys = [ACTION_KEY]
        # vehicle values not given: the sim's defaults (conf/env/default.yaml), not a copy of them
        given = {"cruise_speed": cruise_speed, "sway_speed": sway_speed, "heave_speed": heave_speed,
                 "control_dt": control_dt, "linear_damping": linear_damping,
                 "quadratic_damping": quadratic_damping}  # fmt: skip
        v = {}
        if any(x is None for x in given.values()):
            from auv_torchrl.config import compose

            v = _vehicle_params(compose(config_name="evaluate").env)
        v.update({k: x for k, x in given.items() if x is not None})
        self.speeds = np.array([v["cruise_speed"], v["sway_speed"], v["heave_speed"]], dtype=float)
        self.lin = np.asarray(v["linear_damping"], dtype=float)
        self.quad = np.asarray(v["quadratic_damping"], dtype=float)
        self.thrust = self.lin * self.speeds + self.quad * self.speeds**2  # per axis, as the sim's hydro
        self.dt, self.lookahead, self.sigma = v["control_dt"], lookahead, sigma
        self.kp_v, self.ki_v, self.kd_v = kp_v, ki_v, kd_v
        self.y_int_max, self.jump = y_int_max, jump
        self.dtype = dtype
        self._u_grid = np.linspace(0.0, 1.0, 41)  # fraction of cruise speed tried for U
        self.reset()

    def reset(self) -> None:
        self._state = None  # dict of arrays [M]: y_int, v_int, prev_ev, residual [M, 3], last_pos [M, 3]

    def _fresh(self, m: int) -> dict:
        return {
            "y_int": np.zeros(m),
            "v_int": np.zeros(m),
            "prev_ev": np.full(m, np.nan),
            "residual": np.zeros((m, 3)),
            "last_pos": np.full((m, 3), np.nan),
        }

    def _reset_rows(self, st: dict, rows: np.ndarray) -> None:
        st["y_int"][rows] = 0.0
        st["v_int"][rows] = 0.0
        st["prev_ev"][rows] = np.nan
        st["residual"][rows] = 0.0

    def forward(self, td: TensorDictBase) -> TensorDictBase:
        def get(key, width):
            return td.get(key).detach().cpu().double().numpy().reshape(-1, width)

        pos_t = td.get(POSITION_KEY)
        batch = pos_t.shape[:-1]
        pos = get(POSITION_KEY, 3)
        e = get(("agents", "info", "lateral_error"), 1)[:, 0]
        ev = get(("agents", "info", "vertical_error"), 1)[:, 0]
        psi_p = get(("agents", "info", "path_heading"), 1)[:, 0]
        yaw = get(("agents", "observation", "pose"), 3)[:, 2]
        cur = get(("agents", "observation", "current"), 3)
        m = pos.shape[0]

        if self._state is None or self._state["y_int"].shape[0] != m:
            self._state = self._fresh(m)
        st = self._state
        new = np.linalg.norm(pos - st["last_pos"], axis=1) > self.jump
        if "is_init" in td.keys():  # InitTracker: [*B, 1] per env, or per agent
            init = td.get("is_init").detach().cpu().numpy().astype(bool).reshape(-1)
            new |= init if init.size == m else np.repeat(init, m // max(init.size, 1))
        self._reset_rows(st, new)
        st["last_pos"] = pos.copy()

        # integral LOS course
        dt, delta = self.dt, self.lookahead
        e_eff = e + self.sigma * st["y_int"]
        chi = psi_p - np.arctan2(e_eff, delta)
        st["y_int"] += dt * delta * e / (e_eff**2 + delta**2)
        lim = self.y_int_max / max(self.sigma, 1e-9)
        st["y_int"] = np.clip(st["y_int"], -lim, lim)

        # PID on the standoff: vertical ground speed wanted (m/s, + up)
        d_ev = np.where(np.isnan(st["prev_ev"]), 0.0, (ev - st["prev_ev"]) / dt)
        st["v_int"] = np.clip(st["v_int"] + ev * dt, -5.0, 5.0)
        st["prev_ev"] = ev.copy()
        vz = np.clip(
            -(self.kp_v * ev + self.ki_v * st["v_int"] + self.kd_v * d_ev), -self.speeds[2], self.speeds[2]
        )

        # water-relative velocity for each candidate ground speed U, in the body frame, per-axis scaled
        c, s = np.cos(yaw), np.sin(yaw)
        u = self._u_grid[None, :] * self.speeds[0]  # [1, G]
        gx = u * np.cos(chi)[:, None] - cur[:, :1]
        gy = u * np.sin(chi)[:, None] - cur[:, 1:2]
        gz = np.broadcast_to((vz - cur[:, 2])[:, None], gx.shape)
        vr = np.stack([c[:, None] * gx + s[:, None] * gy, -s[:, None] * gx + c[:, None] * gy, gz], -1)
        # duty per axis: the share of steps that move's thrust must be held to balance the damping at vr
        cmd = np.sign(vr) * (self.lin * np.abs(vr) + self.quad * vr**2) / self.thrust  # [M, G, 3]
        l1 = np.abs(cmd).sum(-1)  # [M, G]
        feasible = l1 <= 1.0
        best = np.where(feasible.any(1), feasible.shape[1] - 1 - np.argmax(feasible[:, ::-1], axis=1), 0)
        cmd = cmd[np.arange(m), best]
        cmd = cmd / np.maximum(np.abs(cmd).sum(-1, keepdims=True), 1.0)

        # error diffusion: the move nearest to the accumulated command
        r = st["residual"] + cmd
        axis = np.argmax(np.abs(r), axis=1)
        sign = np.sign(r[np.arange(m), axis])
        sign = np.where(sign == 0, 1.0, sign)
        r[np.arange(m), axis] -= sign
        st["residual"] = np.clip(r, -2.0, 2.0)
        index = _ACTION_OF[axis, (sign > 0).astype(int)].reshape(batch)
        td.set(ACTION_KEY, _one_hot(index, self.dtype, pos_t.device))
        return td


def _vehicle_params(cfg) -> dict:
    """Speeds, damping and control step of an env config (EnvConfig or its DictConfig)."""
    return {
        "cruise_speed": float(cfg.auv.cruise_speed),
        "sway_speed": float(cfg.auv.sway_speed),
        "heave_speed": float(cfg.auv.heave_speed),
        "control_dt": float(cfg.control_dt),
        "linear_damping": list(cfg.auv.linear_damping),
        "quadratic_damping": list(cfg.auv.quadratic_damping),
    }


def _env_params(env) -> dict:
    """Speeds, damping and control step from the env's public config (AUVPipelineEnv.env_cfg, under any
    TransformedEnv), else {}: the sim's defaults (e.g. for a batched ParallelEnv / SerialEnv)."""
    base = unwrap_env(env)
    return _vehicle_params(base.env_cfg) if isinstance(base, AUVPipelineEnv) else {}


POLICIES = ("random", "los")


def make_policy(name: str, env=None, seed: int | None = None, **kwargs):
    """Build a baseline policy by name: "random" or "los" (env, when given, sets speeds and dtype)."""
    dtype = _action_dtype(env)
    if name == "random":
        return RandomPolicy(seed=seed, dtype=dtype)
    if name == "los":
        return LOSPolicy(dtype=dtype, **{**_env_params(env), **kwargs})
    raise ConfigError(f"unknown policy {name!r}: choose one of {', '.join(POLICIES)} or checkpoint")


def make_random_policy(env=None):
    """Module-level factory for collectors / Evaluator(policy_factory=...)."""
    return make_policy("random", env)


def make_los_policy(env=None):
    """Module-level factory for collectors / Evaluator(policy_factory=...)."""
    return make_policy("los", env)


__all__ = ["RandomPolicy", "LOSPolicy", "make_policy", "make_random_policy", "make_los_policy", "POLICIES"]
