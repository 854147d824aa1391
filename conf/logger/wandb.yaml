defaults:
  - base_logger
  - _self_

backend: wandb
