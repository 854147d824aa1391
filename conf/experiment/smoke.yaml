# @package _global_
# The table1 sweep at toy size, to check a set-up end to end (each job within ~3 minutes on 2 cores):
#   auv-train -m experiment=smoke current.intensity=0.25,1.0 seed=0 && auv-report multirun/smoke
defaults:
  - table1
  - override /recipe: smoke

env:
  camera:
    size: 16
  max_steps: 40
collector:
  frames_per_batch: 100
  num_workers: 1
buffer:
  size: 1000
algo:
  batch_size: 32
  init_random_frames: 100
  updates_per_batch: 2
eval:
  every_frames: 100
  episodes: 1
checkpoint:
  every_frames: 100
