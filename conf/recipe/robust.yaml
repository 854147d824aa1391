# One policy for every current (docs/RESULTS.md, robust): one run (experiment=robust sizes it), then the kept
# checkpoint with the best mean success over the four Table 1 intensities on 50 validation episodes each, the
# same checkpoint for all AUVs, plays 150 Table 1 episodes at each intensity.
defaults:
  - plain
  - _self_

name: robust
select: policy
val_intensities: [0.25, 0.5, 0.75, 1.0]
keep: 3
episodes: 150
eval_intensities: [0.25, 0.5, 0.75, 1.0]
eval_workers: 2  # two evaluations at a time per job, one torch thread each (make robust: one job, 2 cores)
