defaults:
  - base_buffer
  - _self_
