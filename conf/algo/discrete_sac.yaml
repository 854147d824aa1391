defaults:
  - base_algo
  - _self_

# Working values for the three per-AUV discrete SAC agents (docs/TRAINING.md).
name: discrete_sac
lr: 3.0e-4
batch_size: 64
gamma: 0.98
tau: 0.01
alpha_init: 0.2
target_entropy: null  # 0.6 * ln 6 = 1.08 nats
min_alpha: 1.0e-4
updates_per_batch: 8
init_random_frames: 2000
