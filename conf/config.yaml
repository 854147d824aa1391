# auv-train: three AUVs, one discrete-SAC agent each. Every key is typed by auv_torchrl/config.py.
# The defaults are sized so that `make train` finishes on 2 CPU cores within an hour (docs/TRAINING.md).
defaults:
  - base_train
  - env: default
  - current: roms
  - algo: discrete_sac
  - model: default
  - collector: default
  - buffer: default
  - eval: default
  - logger: csv
  - checkpoint: default
  - _self_

seed: 0

# training-time evaluation: a short held-out round every eval.every_frames (auv-eval runs the full 150)
eval:
  episodes: 10
  every_frames: 10000
