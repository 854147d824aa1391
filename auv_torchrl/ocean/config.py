"""Schema of the `current` config group (owned by auv_torchrl.ocean)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class CurrentConfig:
    kind: str = "roms"  # roms | uniform | none
    path: Any = None  # str or list of str; None = the packaged synthetic file
    intensity: float | None = 0.5  # target strength in m/s (see docs/OCEAN.md); None = native speed
    intensity_range: list[float] | None = None  # [lo, hi]: draw each episode's intensity uniformly
    anchor_lon: float = 119.25
    anchor_lat: float = 21.5
    spatial_scale: float = 20.0
    time_scale: float = 60.0
    start_time: float | None = None  # seconds since file reference; None = drawn per episode
    time_outside: str = "error"  # error | clamp | periodic
    bottom: str = "log"  # log | constant
    direction_deg: float = 0.0  # uniform: direction the current flows towards, degrees from east
    extra: dict[str, Any] = field(default_factory=dict)
