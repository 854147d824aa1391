# @package _global_
# One policy for every current, in one job (docs/RESULTS.md, robust):
#   auv-train experiment=robust seed=0            # one job: outputs/robust/sac_s0/
#   auv-train -m experiment=robust seed=0,1,2     # three seeds: multirun/robust/sac_s<seed>/
#   auv-report multirun/robust
# The recipe (conf/recipe/robust.yaml) trains the start stage at 0.5 m/s, warms it at current.intensity,
# chooses each AUV's actor over the four intensities and evaluates the policy at each.
defaults:
  - override /recipe: robust

current:
  intensity: 1.0
eval:
  intensity: 0.5  # the learning curve at the letter's 0.5 m/s, against the run's wall time (eval/step_*.json)

hydra:
  run:
    dir: outputs/${recipe.name}/${recipe.policy}_s${seed}
  sweep:
    dir: multirun/${recipe.name}
    subdir: ${recipe.policy}_s${seed}
