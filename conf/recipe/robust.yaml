# One policy for every current (docs/RESULTS.md, robust): the table1 recipe's start stage (240k frames at
# 0.5 m/s) and one warm run at 1.0 m/s from its best checkpoint (100k frames, critics first); each AUV's actor
# is then the kept checkpoint (stage's or warm run's) with that AUV's best success averaged over the four Table 1
# intensities on 50 validation episodes each, and the composed policy plays 150 Table 1 episodes at each.
defaults:
  - table1
  - _self_

name: robust
select: agent
val_intensities: [0.25, 0.5, 0.75, 1.0]
eval_intensities: [0.25, 0.5, 0.75, 1.0]
eval_workers: 2  # two evaluations at a time per job, one torch thread each (make robust: one job, 2 cores)
