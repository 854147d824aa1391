# auv-eval: evaluate a policy (random | los | checkpoint) on held-out routes and seeds.
defaults:
  - base_evaluate
  - env: default
  - current: roms
  - eval: default
  - _self_

seed: 0
policy: los
checkpoint: null
