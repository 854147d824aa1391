defaults:
  - base_checkpoint
  - _self_

every_frames: 10000
save_buffer: true
