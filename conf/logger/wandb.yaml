defaults:
  - base_logger
  - _self_

backend: wandb
mode: offline  # no network needed; `wandb sync` the run dir's wandb/ later
