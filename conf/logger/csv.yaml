defaults:
  - base_logger
  - _self_

backend: csv
project: auv-torchrl
group: null  # null: the sweep (multirun) directory name, if any
mode: offline  # wandb only
log_every_frames: 1000
