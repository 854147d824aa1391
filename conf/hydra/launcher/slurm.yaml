# Slurm cluster sweep jobs through hydra-submitit-launcher: one array task per (intensity, seed).
# Not installed by default:  pip install -e ".[slurm]"   (the optional extra `slurm` in pyproject.toml)
#   LAUNCHER=slurm SLURM_PARTITION=gpu bash launch/table1.sh
#   auv-train -m hydra/launcher=slurm hydra.launcher.partition=gpu current.intensity=0.25,0.5,0.75,1.0
# Any key below can be overridden the same way (hydra.launcher.<key>=...); the full list is the plugin's
# SlurmQueueConf (https://hydra.cc/docs/plugins/submitit_launcher/). submitit writes each task's logs and
# pickles under the sweep dir, so a sweep stays in one folder.
defaults:
  - submitit_slurm
  - _self_

partition: ${oc.env:SLURM_PARTITION,null}  # null: the cluster's default partition
account: ${oc.env:SLURM_ACCOUNT,null}
timeout_min: 720          # one training run of the default recipe, plus its 150-episode evaluation
nodes: 1
tasks_per_node: 1
cpus_per_task: 8          # collector workers (collector.num_workers) + learner + evaluator
gpus_per_node: 1          # train with device=cuda; 0 for CPU-only partitions
mem_gb: 32
array_parallelism: 16     # at most this many tasks of the array run at once
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
setup:                    # shell lines run before each task, e.g. activating the project venv
  - export MUJOCO_GL=egl PYOPENGL_PLATFORM=egl
