defaults:
  - base_collector
  - _self_

# sized for `make train` on 2 CPU cores in <= 60 min (docs/TRAINING.md has the measurement)
total_frames: 140000
frames_per_batch: 200
num_workers: 2
sync: true  # workers wait while the learner updates (false: MultiAsyncCollector)
torch_threads: 1  # intra-op threads of the learner process
# a curriculum in one run: collect the first start_frames frames at this current.intensity (null: no start stage)
start_intensity: null
start_frames: 0
# the collectors' and the evaluator's copy of the actor; the learner's weights reach it after each round of updates
policy_device: cpu
# local: Collector / MultiSyncCollector / MultiAsyncCollector here; ray: torchrl's RayCollector, num_workers
# remote collectors with envs_per_worker envs each (the ray group: ray.address, ray.num_cpus_per_worker)
backend: local
envs_per_worker: 1
