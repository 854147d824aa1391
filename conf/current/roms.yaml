defaults:
  - base_current
  - _self_

kind: roms
path: null  # null = the packaged synthetic ROMS file of the letter region
intensity: 0.5
