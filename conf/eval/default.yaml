# Evaluation (auv-eval, and the evaluator during training). Schema: EvalConfig in auv_torchrl/config.py.
defaults:
  - base_eval
  - _self_

episodes: 150          # episodes per evaluation; episode k runs on env seed `seed + seed_offset + k`
seed_offset: 1000000   # keeps evaluation seeds (routes, currents) away from training ones
output: null           # auv-eval: also write the JSON here (always written to the run dir as eval.json)
torch_threads: 1       # auv-eval: torch threads; jobs side by side with 2 each spin on each other (docs/REPORTING.md)
video: false           # auv-eval: episode 0 through the AUVs' cameras, a GIF beside each JSON
every_frames: 10000    # training: evaluate every this many collected frames
intensity: null        # training: the evaluator's current (m/s); null: the run's own (auv-eval: current.intensity)
