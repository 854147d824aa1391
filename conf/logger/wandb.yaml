# csv's settings, logged to wandb: offline by default, no network needed (`wandb sync` the run dir's wandb/ later)
defaults:
  - csv
  - _self_

backend: wandb
