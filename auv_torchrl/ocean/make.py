"""`make_current_field(cfg.current, box, duration_s)`: the one entry point the simulator uses."""

from __future__ import annotations

from functools import lru_cache
from importlib.resources import files
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from auv_torchrl.errors import ConfigError
from auv_torchrl.ocean.config import CurrentConfig
from auv_torchrl.ocean.field import Box, CurrentField, SumCurrent, TidalCurrent, UniformCurrent, ZeroCurrent

DEFAULT_ROMS_FILE = Path(files("auv_torchrl.ocean").joinpath("data", "synthetic_scs.nc"))
KINDS = ("roms", "uniform", "tidal", "sum", "none")
SHARED_BY_COMPONENTS = (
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


@lru_cache(maxsize=1)
def _base() -> DictConfig:
    """conf/current/roms.yaml, the preset every current preset sits on, without its defaults list."""
    base = OmegaConf.load(files("auv_torchrl.conf").joinpath("current", "roms.yaml"))
    base.pop("defaults", None)
    return base


def current_config(cfg: Any) -> DictConfig:
    """`cfg` (a CurrentConfig, DictConfig or dict) typed by the schema and completed: a key it leaves out
    takes its value from the packaged conf/current/roms.yaml."""
    try:
        return OmegaConf.merge(OmegaConf.structured(CurrentConfig), _base(), cfg if cfg is not None else {})
    except OmegaConfBaseException as exc:
        raise ConfigError(f"invalid current config: {exc}") from None


def _component(parent: DictConfig, sub: Any) -> dict:
    """A component of a sum: the parent's settings (anchor, scales, path, ...) overridden by the component's,
    with no turbulence or intensity range of its own unless it says so."""
    out = {k: parent[k] for k in SHARED_BY_COMPONENTS if parent[k] is not None}
    out.update({"intensity": None, "turbulence": 0.0})
    out.update(dict(sub.items()) if hasattr(sub, "items") else {})
    return out


def make_current_field(cfg_current: Any, box: Box, duration_s: float) -> CurrentField:
    """Build the field of `cfg_current` (a CurrentConfig, DictConfig or dict) for an operating box in sim
    metres and episodes of duration_s sim seconds. It is ready to query: start_episode(default_rng(0)) has
    been called once; call start_episode(rng) at every episode start. Keys `cfg_current` leaves out take
    their values from the packaged conf/current/roms.yaml (`current_config`)."""
    cfg = current_config(cfg_current)
    kind = cfg.kind
    common = dict(
        intensity=cfg.intensity,
        intensity_range=cfg.intensity_range,
        turbulence=float(cfg.turbulence or 0.0),
        turbulence_tau_s=float(cfg.turbulence_tau_s),
        flip_v_prob=float(cfg.flip_v_prob or 0.0),
    )
    if kind == "none":
        field: CurrentField = ZeroCurrent(box, duration_s)
    elif kind == "uniform":
        field = UniformCurrent(box, duration_s, direction_deg=float(cfg.direction_deg), **common)
    elif kind == "tidal":
        field = TidalCurrent(
            box,
            duration_s,
            direction_deg=float(cfg.direction_deg),
            time_scale=float(cfg.time_scale),
            **common,
        )
    elif kind == "sum":
        parts = []
        for k, sub in enumerate(cfg.components or []):
            if hasattr(sub, "get") and sub.get("kind") == "sum":
                raise ConfigError(f"current.components[{k}]: a sum cannot contain a sum")
            parts.append(make_current_field(_component(cfg, sub), box, duration_s))
        field = SumCurrent(box, duration_s, parts, **common)
    elif kind == "roms":
        from auv_torchrl.ocean.roms_field import RomsCurrent

        field = RomsCurrent.from_config(cfg, box, duration_s, **common)
    else:
        raise ConfigError(f"current.kind must be one of {KINDS}, got {kind!r}")
    field.start_episode(np.random.default_rng(0))
    return field
