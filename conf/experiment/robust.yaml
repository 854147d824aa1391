# @package _global_
# One policy for every current, in one run (docs/RESULTS.md, robust):
#   auv-train experiment=robust seed=0            # one job: outputs/robust/sac_s0/
#   auv-train -m experiment=robust seed=0,1,2     # three seeds: multirun/robust/sac_s<seed>/
#   auv-report multirun/robust
# 240k frames at 0.5 m/s, then 120k on currents drawn from [0.25, 1.2] m/s (the flip as always); the replay
# keeps the last 200k transitions. The recipe (conf/recipe/robust.yaml) chooses and evaluates the policy.
defaults:
  - override /recipe: robust

collector:
  total_frames: 360000
  start_intensity: 0.5
  start_frames: 240000
current:
  intensity_range: [0.25, 1.2]
buffer:
  size: 200000
checkpoint:
  every_frames: 20000
  save_buffer: false
eval:
  every_frames: 20000
  intensity: 0.5  # the learning curve at the letter's 0.5 m/s, against the run's wall time (eval/step_*.json)

hydra:
  run:
    dir: outputs/${recipe.name}/${recipe.policy}_s${seed}
  sweep:
    dir: multirun/${recipe.name}
    subdir: ${recipe.policy}_s${seed}
