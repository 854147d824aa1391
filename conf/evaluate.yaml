# auv-eval: evaluate a policy (random | los | checkpoint) on held-out routes and seeds (docs/BASELINES.md).
#   auv-eval policy=los current.intensity=0.5 eval.episodes=150 seed=0 eval.output=results/los_0.5.json
defaults:
  - base_evaluate
  - env: default
  - current: roms
  - eval: default
  - _self_
  - override hydra/help: eval
  - override hydra/launcher: local_parallel

seed: 0
policy: los        # random | los | checkpoint | pretrained (the packaged policy)
checkpoint: null   # policy=checkpoint: a policy.pt or a training run dir
label: null        # auv-report's row group for this result (null: sac, sac-robust, sac-curriculum, los, ...)
extra: {}
