# Local parallel Hydra jobs through hydra-joblib-launcher (installed with the project); n_jobs from the
# env AUV_N_JOBS (default 2). launch/*.sh use it for the auv-eval sweeps (baselines) with
# LAUNCHER=local_parallel:  auv-eval -m hydra/launcher=local_parallel policy=los,random current.intensity=...
# Not for auv-train: its collector and evaluator worker processes cannot start inside joblib's loky workers
# (loky's pickler cannot send the memory-mapped replay/env objects; see docs/REPORTING.md), so the scripts
# run parallel training jobs as separate auv-train processes instead.
defaults:
  - joblib
  - _self_

n_jobs: ${oc.decode:${oc.env:AUV_N_JOBS,2}}
backend: loky
