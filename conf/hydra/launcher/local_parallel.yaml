# Local parallel sweep jobs through hydra-joblib-launcher (installed with the project).
#   bash launch/table1.sh                      # LAUNCHER=local_parallel is the script's default
#   auv-train -m hydra/launcher=local_parallel hydra.launcher.n_jobs=4 current.intensity=0.25,0.5
# n_jobs: jobs at once (env AUV_N_JOBS, default 2). Each job starts collector.num_workers env processes of
# its own, so keep n_jobs * (collector.num_workers + 1) near the number of cores.
defaults:
  - joblib
  - _self_

n_jobs: ${oc.decode:${oc.env:AUV_N_JOBS,2}}
backend: loky
