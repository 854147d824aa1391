"""Schema of the `current` config group (owned by auv_torchrl.ocean): names and types; the values are in
conf/current/<kind>.yaml. Semantics: docs/OCEAN.md."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from omegaconf import MISSING


@dataclass
class CurrentConfig:
    kind: str = MISSING  # roms | uniform | tidal | sum | none
    path: Any = MISSING  # str or list of str; None = the packaged synthetic file
    intensity: float | None = MISSING  # target strength in m/s (see docs/OCEAN.md); None = native speed
    intensity_range: list[float] | None = MISSING  # [lo, hi]: draw each episode's intensity uniformly
    anchor_lon: float = MISSING
    anchor_lat: float = MISSING
    spatial_scale: float = MISSING  # ROMS metres per sim metre (horizontal)
    time_scale: float = MISSING  # ROMS seconds per sim second
    start_time: float | None = MISSING  # seconds since file reference; None = drawn per episode
    time_outside: str = MISSING  # error | clamp | periodic
    space_outside: str = MISSING  # error | clamp: a mapped point off the ROMS grid
    bottom: str = MISSING  # log | constant: below the deepest rho level
    z0: float = MISSING  # bottom roughness length (m) of the log law
    # local: z is height above the local seabed | anchor: depth = h(anchor) - z
    depth_reference: str = MISSING
    direction_deg: float = MISSING  # uniform/tidal: direction the current flows towards, degrees from east
    flip_v_prob: float = MISSING  # per episode, the chance that v (north) is negated (mirrored about east)
    turbulence: float = MISSING  # OU turbulence std per horizontal component, as a fraction of intensity
    turbulence_tau_s: float = MISSING  # OU correlation time (sim seconds)
    components: list[Any] = MISSING  # kind=sum: current configs (dicts) to add up
    extra: dict[str, Any] = MISSING
