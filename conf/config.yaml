# auv-train: three AUVs, one discrete-SAC agent each. Every key is typed by auv_torchrl/config.py.
# The defaults are sized so that `make train` finishes on 2 CPU cores within an hour (docs/TRAINING.md).
defaults:
  - base_train
  - env: default
  - current: roms
  - algo: discrete_sac
  - model: default
  - collector: default
  - ray: default
  - buffer: default
  - eval: default
  - logger: csv
  - checkpoint: default
  - recipe: plain
  - _self_
  - experiment: null  # a preset over all of the above: table1 | robust | smoke (conf/experiment/)
  - override hydra/help: train
  - override hydra/launcher: local_parallel

seed: 0
device: auto     # the learner's device: cuda when available, else cpu (docs/TRAINING.md, Device)
resume: null     # a run dir: continue it from its last checkpoint
init_from: null  # a run dir: a fresh run starting from its agents (warm start, curriculum)

# 32x32 cameras for training: 4x fewer pixels per CNN pass than the env default 64 (docs/TRAINING.md);
# evaluate the policy with the same env.camera.size (policy.pt records it and load_policy checks it)
env:
  camera:
    size: 32

# training-time evaluation: a short held-out round every eval.every_frames (auv-eval runs the full 150)
eval:
  episodes: 10

# the recipe states these for every stage of a job (conf/recipe/)
collector:
  flip_current_v: ${recipe.flip}
checkpoint:
  keep: ${recipe.keep}
