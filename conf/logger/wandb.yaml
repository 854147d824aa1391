defaults:
  - base_logger
  - _self_

backend: wandb
project: auv-torchrl
group: null  # null: the sweep (multirun) directory name, if any
mode: offline  # no network needed; `wandb sync` the run dir's wandb/ later
log_every_frames: 1000
