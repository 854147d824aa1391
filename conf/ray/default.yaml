defaults:
  - base_ray
  - _self_

# collector.backend=ray only (docs/TRAINING.md, "Ray backend")
address: null  # null: a private local Ray instance for the run; auto or HOST:PORT: join that cluster
num_cpus_per_worker: 1  # CPUs each remote collector reserves
