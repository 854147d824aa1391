# auv-train: three AUVs, one discrete-SAC agent each. Every key is typed by auv_torchrl/config.py.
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
