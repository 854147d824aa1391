defaults:
  - base_algo
  - _self_

# The letter's literal values (see docs/TRAINING.md for why -6 pins the temperature at its floor).
name: discrete_sac
lr: 5.0e-4
batch_size: 256
alpha_init: 1.0
target_entropy: -6.0
