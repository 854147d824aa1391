"""Check an `env` config (and the current's intensity) before any simulation starts: one ConfigError each."""

from __future__ import annotations

import math

from auv_torchrl.errors import ConfigError

REWARDS = ("shaped", "paper_literal")
BACKENDS = ("opengl", "raycast")
WATERS = ("fog", "exponential")


def _num(name, value, lo=None, lo_open=False):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x) or (lo is not None and (x <= lo if lo_open else x < lo)):
        raise ConfigError(f"{name} must be {'>' if lo_open else '>='} {lo}, got {value!r}")
    return x


def validate_env_config(env, current=None) -> None:
    n = env.n_agents
    if not isinstance(n, int) or n < 1:
        raise ConfigError(f"env.n_agents must be an integer >= 1, got {n!r}")
    offsets = list(env.offsets)
    if len(offsets) != n:
        raise ConfigError(
            f"env.offsets must give one lateral offset per AUV: {n} AUVs but {len(offsets)} offsets"
        )
    offsets = [_num("env.offsets[]", o) for o in offsets]
    min_gap = env.auv.diameter + 0.25
    srt = sorted(offsets)
    for a, b in zip(srt, srt[1:], strict=False):
        if b - a < min_gap:
            raise ConfigError(
                f"env.offsets overlap: AUV tracks at {a} and {b} m are closer than {min_gap:.2f} m "
                f"(hull diameter + 0.25 m)"
            )
    size = env.camera.size
    if not isinstance(size, int) or size < 1:
        raise ConfigError(f"env.camera.size must be an integer >= 1 pixel, got {size!r}")
    if env.camera.backend not in BACKENDS:
        raise ConfigError(f"env.camera.backend must be one of {BACKENDS}, got {env.camera.backend!r}")
    _num("env.camera.fovy", env.camera.fovy, 0, lo_open=True)
    if env.camera.fovy >= 180:
        raise ConfigError(f"env.camera.fovy must be < 180 degrees, got {env.camera.fovy}")
    if env.camera.water not in WATERS:
        raise ConfigError(f"env.camera.water must be one of {WATERS}, got {env.camera.water!r}")
    fog = (
        _num("env.camera.fog_start", env.camera.fog_start, 0),
        _num("env.camera.fog_end", env.camera.fog_end, 0),
    )
    if fog[1] <= fog[0]:
        raise ConfigError(
            f"env.camera.fog_end ({fog[1]}) must be greater than env.camera.fog_start ({fog[0]})"
        )
    for key in ("attenuation", "backscatter"):
        vals = list(getattr(env.camera, key))
        if len(vals) != 3:
            raise ConfigError(f"env.camera.{key} must be three numbers >= 0 (R, G, B), got {vals!r}")
        for v in vals:
            _num(f"env.camera.{key}[]", v, 0)
    if env.reward not in REWARDS:
        raise ConfigError(f"env.reward must be one of {REWARDS}, got {env.reward!r}")
    _num("env.standoff", env.standoff, 0, lo_open=True)
    _num("env.physics_dt", env.physics_dt, 0, lo_open=True)
    _num("env.control_dt", env.control_dt, 0, lo_open=True)
    ratio = env.control_dt / env.physics_dt
    if abs(ratio - round(ratio)) > 1e-6:
        raise ConfigError(
            f"env.control_dt ({env.control_dt}) must be a whole multiple of env.physics_dt ({env.physics_dt})"
        )
    if not isinstance(env.max_steps, int) or env.max_steps < 1:
        raise ConfigError(f"env.max_steps must be an integer >= 1, got {env.max_steps!r}")
    p = env.pipeline
    _num("env.pipeline.length", p.length, 0, lo_open=True)
    _num("env.pipeline.diameter", p.diameter, 0, lo_open=True)
    _num("env.pipeline.segment_length", p.segment_length, 0, lo_open=True)
    _num("env.pipeline.bend_radius", p.bend_radius, 0)
    if not isinstance(p.n_bends, int) or p.n_bends < 0:
        raise ConfigError(f"env.pipeline.n_bends must be an integer >= 0, got {p.n_bends!r}")
    if not 0 <= p.min_bend_deg <= p.max_bend_deg <= 90:
        raise ConfigError(
            f"env.pipeline needs 0 <= min_bend_deg <= max_bend_deg <= 90, got "
            f"{p.min_bend_deg}, {p.max_bend_deg}"
        )
    a = env.auv
    for key in ("length", "diameter", "cruise_speed", "sway_speed", "heave_speed", "mass"):
        _num(f"env.auv.{key}", getattr(a, key), 0, lo_open=True)
    for key in ("linear_damping", "quadratic_damping", "angular_linear_damping", "angular_quadratic_damping"):
        vals = list(getattr(a, key))
        if len(vals) != 3:
            raise ConfigError(
                f"env.auv.{key} must have 3 values (surge/roll, sway/pitch, heave/yaw), got {vals}"
            )
        for v in vals:
            _num(f"env.auv.{key}[]", v, 0)
    t = env.thresholds
    _num("env.thresholds.max_lateral", t.max_lateral, 0, lo_open=True)
    _num("env.thresholds.success_radius", t.success_radius, 0, lo_open=True)
    if not 0 <= t.min_vertical < env.standoff < t.max_vertical:
        raise ConfigError(
            f"env.thresholds need 0 <= min_vertical < standoff < max_vertical, got "
            f"{t.min_vertical}, {env.standoff}, {t.max_vertical}"
        )
    if current is not None:
        inten = getattr(current, "intensity", None)
        if inten is not None:
            _num("current.intensity", inten, 0)
        rng = getattr(current, "intensity_range", None)
        if rng is not None:
            rng = list(rng)
            if len(rng) != 2 or _num("current.intensity_range[0]", rng[0], 0) > _num(
                "current.intensity_range[1]", rng[1], 0
            ):
                raise ConfigError(f"current.intensity_range must be [lo, hi] with 0 <= lo <= hi, got {rng}")
