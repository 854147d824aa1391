defaults:
  - base_checkpoint
  - _self_

every_frames: 10000
keep: 2
save_buffer: true
