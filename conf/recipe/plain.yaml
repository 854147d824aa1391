# auv-train's default recipe: one run from scratch at current.intensity (collector.total_frames), its final
# policy, no Table 1 evaluation. Schema: RecipeConfig in auv_torchrl/config.py; what a job does with it:
# auv_torchrl/training/recipe.py. experiment=table1 and experiment=smoke set the sweep's recipe.
defaults:
  - base_recipe
  - _self_

name: plain
policy: sac             # sac: train | los, random: a baseline job (its Table 1 episodes only)
start_intensity: null   # m/s of a start stage shared by the sweep's jobs of a seed; null: none
start_frames: 0         # the start stage's frames
warm_frames: null       # with a start stage: each job's own frames, warm-started from the stage
warmup_updates: 0       # a warm start's first updates train the critics only (algo.critic_warmup_updates)
flip: 0.5               # collector.flip_current_v of every stage: the chance a training current's v is negated
select: none            # none: the final policy | policy: the best kept checkpoint | agent: the best per AUV
val_episodes: 50        # select: validation episodes per kept checkpoint, at the job's intensity
start_val_episodes: null  # the start stage's choice (at start_intensity) plays these instead; null: val_episodes
val_intensities: null   # where candidates are validated (their mean over them decides); null: the job's intensity
val_seed_offset: 2000000  # their env seeds: seed + this + k (Table 1's: eval.seed_offset, 1000000)
keep: 2                 # kept checkpoints of every stage (checkpoint.keep)
warm_keep: null         # with a start stage: the warm-started job's kept checkpoints instead; null: keep
stage_candidates: true  # with a start stage and select: its kept checkpoints are candidates too; false: the job's only
warm_actor_ema: null    # with a start stage: the warm-started job's algo.actor_ema instead; null: algo's
warm_algo: {}           # with a start stage: algo keys the warm-started job sets instead, e.g. {target_entropy: 0.5}
episodes: 0             # Table 1 episodes of the chosen policy at the job's intensity (eval/table1.json)
eval_intensities: null  # a list: those episodes at each of them instead (eval/table1_i<X>.json)
eval_workers: 1         # processes playing the validation and Table 1 evaluations side by side
stage_dir: null         # the start stages' cache, a folder per config hash; null: stages/ beside the job dir
