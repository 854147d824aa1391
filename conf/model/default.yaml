defaults:
  - base_model
  - _self_
