defaults:
  - base_collector
  - _self_

total_frames: 100000
frames_per_batch: 200
num_workers: 2
