# `auv-eval --help`, chosen by `override hydra/help: eval` in conf/evaluate.yaml (Hydra's own: --hydra-help)
app_name: auv-eval
header: |-
  ${hydra.help.app_name}: evaluate a policy (random | los | checkpoint | pretrained) on held-out routes and seeds, write
  the eval JSON (a table of success rates with Wilson 95% intervals is printed too).

  Usage: ${hydra.help.app_name} policy=random|los|checkpoint|pretrained [checkpoint=RUN_DIR] [KEY=VALUE ...]
footer: |-
  The composed config: ${hydra.help.app_name} --cfg job [KEY=VALUE ...]. Hydra's own flags: --hydra-help.
  Docs (in the source tree): README.md, docs/BASELINES.md (the baselines), docs/REPORTING.md (Table 1).
template: |-
  ${hydra.help.header}

  Config groups (GROUP=OPTION; auv-eval reads env, current and eval; checkpoint=PATH names the policy):
  $APP_CONFIG_GROUPS
  Examples:
    auv-eval policy=los current.intensity=0.5 eval.episodes=150    the line-of-sight + PID baseline
    auv-eval policy=random seed=1                                  the random baseline
    auv-eval policy=checkpoint checkpoint=RUN_DIR                  a training run's agents (or a policy.pt)
    auv-eval policy=pretrained current.intensity=1.0               the policy shipped in the package
    auv-eval -m policy=los current.intensity=0.25,0.5,0.75,1.0     a sweep: one eval.json per intensity
    auv-eval policy=los eval.output=results/los_0.5.json           where the JSON goes

  ${hydra.help.footer}
