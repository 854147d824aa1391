defaults:
  - base_collector
  - _self_
