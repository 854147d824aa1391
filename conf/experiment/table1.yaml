# @package _global_
# The letter's Table 1 as one multirun (make sweep; docs/REPORTING.md):
#   auv-train -m experiment=table1 current.intensity=0.25,0.5,0.75,1.0 seed=0
#   auv-train -m experiment=table1 recipe.policy=los,random current.intensity=0.25,0.5,0.75,1.0 seed=0
#   auv-report multirun/table1
# One job per (policy, intensity, seed) in multirun/<recipe>/<policy>_i<intensity>_s<seed>/; rerunning the
# same command continues the unfinished jobs and skips the finished ones.
defaults:
  - override /recipe: table1

hydra:
  run:
    dir: outputs/${recipe.name}/${recipe.policy}_i${current.intensity}_s${seed}
  sweep:
    dir: multirun/${recipe.name}
    subdir: ${recipe.policy}_i${current.intensity}_s${seed}
