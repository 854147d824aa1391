defaults:
  - base_current
  - _self_

kind: none
intensity: 0.0
