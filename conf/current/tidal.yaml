# Spatially uniform M2 + K1 tidal current (docs/OCEAN.md).
defaults:
  - base_current
  - _self_

kind: tidal
intensity: 0.5
direction_deg: 90.0
time_scale: 60.0
