# Spatially uniform M2 + K1 tidal current (docs/OCEAN.md). Every other value (intensity, turbulence, time_scale:
# the tide's clock) is roms.yaml's.
defaults:
  - roms
  - _self_

kind: tidal
direction_deg: 90.0  # the direction the current flows towards, degrees from east
