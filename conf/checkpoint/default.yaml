defaults:
  - base_checkpoint
  - _self_
