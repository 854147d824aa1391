# The default launcher of auv-train and auv-eval multiruns: hydra.launcher.n_jobs jobs at once on this machine,
# each in a fresh process (auv_torchrl/training/launcher), its output in JOB_DIR/job.log. n_jobs: the env
# AUV_N_JOBS, default 2 (two training jobs side by side on 2 cores each run about as fast as one alone).
#   auv-train -m experiment=table1 current.intensity=0.25,0.5,0.75,1.0 seed=0 hydra.launcher.n_jobs=4
defaults:
  - local_parallel_schema
  - _self_

n_jobs: ${oc.decode:${oc.env:AUV_N_JOBS,2}}
