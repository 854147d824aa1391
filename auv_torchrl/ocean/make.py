"""`make_current_field(cfg.current, box, duration_s)`: the one entry point the simulator uses."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path
from typing import Any

import numpy as np

from auv_torchrl.errors import ConfigError
from auv_torchrl.ocean.field import Box, CurrentField, SumCurrent, TidalCurrent, UniformCurrent, ZeroCurrent

DEFAULT_ROMS_FILE = Path(files("auv_torchrl.ocean").joinpath("data", "synthetic_scs.nc"))
KINDS = ("roms", "uniform", "tidal", "sum", "none")


def _get(cfg: Any, key: str, default=None):
    if cfg is None:
        return default
    if isinstance(cfg, dict):
        return cfg.get(key, default)
    return getattr(cfg, key, default)


def _merged(parent: Any, sub: Any) -> dict:
    """A component's config: the parent's keys (anchor, scales, path, ...) overridden by the component's,
    with no turbulence or intensity range of its own unless it says so."""
    keys = (
        "path",
        "anchor_lon",
        "anchor_lat",
        "spatial_scale",
        "time_scale",
        "start_time",
        "time_outside",
        "space_outside",
        "bottom",
        "z0",
        "depth_reference",
        "direction_deg",
    )
    out = {k: _get(parent, k) for k in keys if _get(parent, k) is not None}
    out.update({"intensity": None, "turbulence": 0.0})
    out.update(dict(sub.items()) if hasattr(sub, "items") else {})
    return out


def make_current_field(cfg_current: Any, box: Box, duration_s: float) -> CurrentField:
    """Build the field of `cfg_current` (a CurrentConfig, DictConfig or dict) for an operating box in sim
    metres and episodes of duration_s sim seconds. It is ready to query: start_episode(default_rng(0)) has
    been called once; call start_episode(rng) at every episode start."""
    kind = _get(cfg_current, "kind", "roms")
    common = dict(
        intensity=_get(cfg_current, "intensity", 0.5),
        intensity_range=_get(cfg_current, "intensity_range"),
        turbulence=float(_get(cfg_current, "turbulence", 0.0) or 0.0),
        turbulence_tau_s=float(_get(cfg_current, "turbulence_tau_s", 20.0)),
        flip_v_prob=float(_get(cfg_current, "flip_v_prob", 0.0) or 0.0),
    )
    if kind == "none":
        field: CurrentField = ZeroCurrent(box, duration_s)
    elif kind == "uniform":
        field = UniformCurrent(
            box, duration_s, direction_deg=float(_get(cfg_current, "direction_deg", 0.0)), **common
        )
    elif kind == "tidal":
        field = TidalCurrent(
            box,
            duration_s,
            direction_deg=float(_get(cfg_current, "direction_deg", 0.0)),
            time_scale=float(_get(cfg_current, "time_scale", 60.0)),
            **common,
        )
    elif kind == "sum":
        parts = []
        for k, sub in enumerate(_get(cfg_current, "components") or []):
            if _get(sub, "kind") == "sum":
                raise ConfigError(f"current.components[{k}]: a sum cannot contain a sum")
            parts.append(_build(_merged(cfg_current, sub), box, duration_s))
        field = SumCurrent(box, duration_s, parts, **common)
    elif kind == "roms":
        from auv_torchrl.ocean.roms_field import RomsCurrent

        field = RomsCurrent.from_config(cfg_current, box, duration_s, **common)
    else:
        raise ConfigError(f"current.kind must be one of {KINDS}, got {kind!r}")
    field.start_episode(np.random.default_rng(0))
    return field


def _build(cfg_current: Any, box: Box, duration_s: float) -> CurrentField:
    return make_current_field(cfg_current, box, duration_s)
