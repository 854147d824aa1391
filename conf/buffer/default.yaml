defaults:
  - base_buffer
  - _self_

size: 100000
compact: true
