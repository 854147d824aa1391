# The table1 recipe at toy size (experiment=smoke sizes the env and the learner to match): a check that a
# set-up runs a whole sweep, each job in a minute or two on 2 cores; its numbers mean nothing.
defaults:
  - table1
  - _self_

name: smoke
start_frames: 300
warm_frames: 200
warmup_updates: 4
val_episodes: 2
keep: 2
episodes: 3
