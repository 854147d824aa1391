# Spatially uniform, steady current (docs/OCEAN.md). The ROMS-only keys are roms.yaml's.
defaults:
  - roms
  - _self_

kind: uniform
intensity: 0.5
intensity_range: null
direction_deg: 90.0  # the direction the current flows towards, degrees from east
flip_v_prob: 0.0
turbulence: 0.0
turbulence_tau_s: 20.0
