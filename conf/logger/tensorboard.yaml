defaults:
  - base_logger
  - _self_

backend: tensorboard
