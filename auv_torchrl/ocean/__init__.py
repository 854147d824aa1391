"""Ocean currents: ROMS reader, current fields in the simulator frame, synthetic ROMS generator."""

from __future__ import annotations

from auv_torchrl.ocean.field import (
    CurrentField,
    OrnsteinUhlenbeck,
    SumCurrent,
    TidalCurrent,
    UniformCurrent,
    ZeroCurrent,
)
from auv_torchrl.ocean.make import DEFAULT_ROMS_FILE, make_current_field

__all__ = [
    "CurrentField",
    "DEFAULT_ROMS_FILE",
    "OrnsteinUhlenbeck",
    "SumCurrent",
    "TidalCurrent",
    "UniformCurrent",
    "ZeroCurrent",
    "make_current_field",
]
