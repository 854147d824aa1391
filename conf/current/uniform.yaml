defaults:
  - base_current
  - _self_

kind: uniform
intensity: 0.5
direction_deg: 90.0
