# `auv-train --help`, chosen by `override hydra/help: train` in conf/config.yaml (Hydra's own: --hydra-help)
app_name: auv-train
header: |-
  ${hydra.help.app_name}: train three AUVs to follow a seabed pipeline, one discrete-SAC agent each.

  Usage: ${hydra.help.app_name} [KEY=VALUE ...] [GROUP=OPTION ...]     a sweep: ${hydra.help.app_name} -m KEY=A,B ...
footer: |-
  The composed config: ${hydra.help.app_name} --cfg job [KEY=VALUE ...]. Hydra's own flags: --hydra-help.
  Docs (in the source tree): README.md, docs/TRAINING.md (runs, resume, loggers), docs/REPORTING.md (sweeps).
template: |-
  ${hydra.help.header}

  Config groups (GROUP=OPTION; base_* are the schemas, not options):
  $APP_CONFIG_GROUPS
  Examples:
    make train                                        seed 0 at 0.5 m/s, into outputs/DATE/TIME
    auv-train current.intensity=0.75 seed=1           any key of the config, by its dotted name
    auv-train -m current.intensity=0.25,0.5,0.75,1.0  a sweep: one run per intensity, into multirun/
    auv-train -m experiment=table1 current.intensity=0.25,0.5,0.75,1.0 seed=0
                                                      Table 1 (make sweep); rerun it to continue
    auv-train resume=RUN_DIR                          continue a run from its last checkpoint
    auv-train init_from=RUN_DIR current.intensity=1   a new run that starts from that run's agents
    auv-train logger=wandb                            needs the extra: pip install "auv-torchrl[wandb]"
    auv-eval policy=checkpoint checkpoint=RUN_DIR     evaluate the trained agents on held-out episodes

  ${hydra.help.footer}
