defaults:
  - base_algo
  - _self_

# Working values for the three per-AUV discrete SAC agents (docs/TRAINING.md, "Learning speed").
name: discrete_sac
lr: 3.0e-4
batch_size: 64
gamma: 0.98
tau: 0.01
# 0.05, not 0.2: a step of progress is worth ~0.1 reward, and the temperature moves slowly at lr 3e-4, so a
# larger start lets the entropy bonus swamp the task (docs/TRAINING.md)
alpha_init: 0.05
target_entropy: null  # 0.6 * ln 6 = 1.08 nats
min_alpha: 1.0e-4
max_alpha: null  # no ceiling
updates_per_batch: 16  # gradient steps per collected batch (docs/TRAINING.md, "Learning speed")
init_random_frames: 1000
front_bias: 0.0  # > 0: initial actors favour `front` (1.5: ~47% vs 17% uniform); docs/TRAINING.md
actor_ema: null  # e.g. 0.999: evaluate and export the actors' moving average over updates; null: the learner's
critic_warmup_updates: 0  # the first N updates train the critics only (a warm start: init_from)
