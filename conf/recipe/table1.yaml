# The default Table 1 recipe (docs/RESULTS.md, the default sweep): a start stage of 240k frames at 0.5 m/s,
# shared by the seed's jobs; its best kept checkpoint on validation at 0.5 m/s warm-starts each job, which
# trains 100k frames at its own intensity (critics first, 2000 updates); each AUV's actor is then chosen among
# the stage's and the job's kept checkpoints on 50 validation episodes at the job's intensity, and evaluated
# on the 150 Table 1 episodes.
defaults:
  - plain
  - _self_

name: table1
start_intensity: 0.5
start_frames: 240000
warm_frames: 100000
warmup_updates: 2000
select: agent
keep: 3
episodes: 150
