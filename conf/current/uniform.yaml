# Spatially uniform, steady current (docs/OCEAN.md). Every other value (intensity, turbulence) is roms.yaml's.
defaults:
  - roms
  - _self_

kind: uniform
direction_deg: 90.0  # the direction the current flows towards, degrees from east
