defaults:
  - base_eval
  - _self_
