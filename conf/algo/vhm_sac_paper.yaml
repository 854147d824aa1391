defaults:
  - base_algo
  - _self_

# The letter's values where it states them (lr, batch, initial temperature, target entropy; docs/TRAINING.md
# says why -6 pins the temperature at its floor), textbook SAC values where it does not.
name: discrete_sac
lr: 5.0e-4
batch_size: 256
gamma: 0.99
tau: 0.005
alpha_init: 1.0
target_entropy: -6.0
min_alpha: 1.0e-4
max_alpha: null
updates_per_batch: 1
init_random_frames: 1000
front_bias: 0.0
critic_warmup_updates: 0
actor_ema: null
