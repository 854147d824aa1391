"""Schema of the `current` config group (owned by auv_torchrl.ocean). Semantics: docs/OCEAN.md."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class CurrentConfig:
    kind: str = "roms"  # roms | uniform | tidal | sum | none
    path: Any = None  # str or list of str; None = the packaged synthetic file
    intensity: float | None = 0.5  # target strength in m/s (see docs/OCEAN.md); None = native speed
    intensity_range: list[float] | None = None  # [lo, hi]: draw each episode's intensity uniformly
    anchor_lon: float = 119.25
    anchor_lat: float = 21.5
    spatial_scale: float = 100.0  # ROMS metres per sim metre (horizontal)
    time_scale: float = 60.0  # ROMS seconds per sim second
    start_time: float | None = None  # seconds since file reference; None = drawn per episode
    time_outside: str = "error"  # error | clamp | periodic
    space_outside: str = "error"  # error | clamp: a mapped point off the ROMS grid
    bottom: str = "log"  # log | constant: below the deepest rho level
    z0: float = 0.01  # bottom roughness length (m) of the log law
    depth_reference: str = (
        "local"  # local: z is height above the local seabed | anchor: depth = h(anchor) - z
    )
    direction_deg: float = 0.0  # uniform/tidal: direction the current flows towards, degrees from east
    flip_v_prob: float = 0.0  # per episode, the chance that v (north) is negated (mirrored about east)
    turbulence: float = 0.0  # OU turbulence std per horizontal component, as a fraction of intensity
    turbulence_tau_s: float = 20.0  # OU correlation time (sim seconds)
    components: list[Any] = field(default_factory=list)  # kind=sum: current configs (dicts) to add up
    extra: dict[str, Any] = field(default_factory=dict)
