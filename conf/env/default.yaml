defaults:
  - base_env
  - _self_
