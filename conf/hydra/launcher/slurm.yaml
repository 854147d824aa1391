# Slurm cluster sweep jobs through hydra-submitit-launcher: one array task per job of the multirun.
# In the `slurm` extra:  pip install "auv-torchrl[slurm]"
#   auv-train -m experiment=table1 hydra/launcher=slurm hydra.launcher.partition=gpu \
#     current.intensity=0.25,0.5,0.75,1.0 seed=0,1,2
# Before the time limit Slurm sends SIGUSR2 (signal_delay_s ahead): the job checkpoints, and submitit requeues
# it (time limits up to max_num_timeout times); the requeued job resumes from that checkpoint (docs/REPORTING.md).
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
max_num_timeout: 3        # requeues after a time limit (submitit requeues preemptions without a limit)
signal_delay_s: 120       # SIGUSR2 this long before the limit: time for one checkpoint
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
setup:                    # shell lines run before each task, e.g. activating the project venv
  - export MUJOCO_GL=egl PYOPENGL_PLATFORM=egl
