# Still water. The other keys are roms.yaml's (unused by kind=none).
defaults:
  - roms
  - _self_

kind: none
intensity: 0.0
