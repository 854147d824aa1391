"""collector.backend=ray: torchrl's RayCollector, `collector.num_workers` remote collectors (Ray actors) with
`collector.envs_per_worker` envs each, on a private local Ray instance (ray.address=null) or on a cluster."""

from __future__ import annotations

import ray
from omegaconf import DictConfig
from torchrl.collectors import Collector, MultiSyncCollector
from torchrl.collectors.distributed import RayCollector

from auv_torchrl.envs import EnvFactory
from auv_torchrl.training.workers import worker_error


def ray_init_config(cfg: DictConfig) -> dict:
    """ray.init's kwargs: join ray.address, or start a private instance on 127.0.0.1 without a dashboard."""
    address = cfg.ray.address
    if address is not None:
        return {"address": str(address), "include_dashboard": False, "log_to_driver": False}
    return {"_node_ip_address": "127.0.0.1", "include_dashboard": False, "log_to_driver": False}


def one_row_per_env(batch):
    """[collectors, envs, T] -> [collectors * envs, T]: the replay takes [T] or [W, T] batches."""
    return batch.reshape(-1, batch.shape[-1])


class AUVRayCollector(RayCollector):
    """RayCollector with `update_policy_weights_()` taking the weights or reading them from the local policy."""

    def update_policy_weights_(self, policy_or_weights=None, **kwargs) -> None:
        try:
            super().update_policy_weights_(
                self.policy if policy_or_weights is None else policy_or_weights, **kwargs
            )
        except ray.exceptions.RayActorError as exc:  # a dead actor: one line, not a traceback
            raise worker_error([], exc) from None

    def shutdown(self, timeout: float | None = None, shutdown_ray: bool = False) -> None:
        """Kill the actors and release the Ray runtime (torchrl's lease stops the Ray instance this process
        started), also where an actor died or the collector already shut itself down at its last batch."""
        try:
            super().shutdown(timeout=timeout, shutdown_ray=shutdown_ray)
        except Exception:  # a dead actor: what is left is the lease
            self._remote_collectors.clear()
            self._runtime_lease.release()


def make_ray_collector(cfg: DictConfig, actor, cfg_container: dict, frames_done: int) -> RayCollector:
    """The remote collectors of the stage that frames_done is in (builders.collector_stage), seeded, their
    policies at the learner's weights.

    A dead actor is not restarted (max_restarts=0): its batch's ray.get raises RayActorError, which
    training/workers.worker_error turns into one line; `auv-train resume=RUN_DIR` continues the run."""
    from auv_torchrl.training.builders import collector_stage

    c = cfg.collector
    cfg_container, until = collector_stage(cfg, cfg_container, frames_done)
    n_envs = int(c.envs_per_worker)
    coll = AUVRayCollector(
        EnvFactory(cfg_container, threads=1),
        actor,
        frames_per_batch=int(c.frames_per_batch),
        total_frames=max(until - frames_done, int(c.frames_per_batch)),
        init_random_frames=max(int(cfg.algo.init_random_frames) - frames_done, 0),
        collector_class=Collector if n_envs == 1 else MultiSyncCollector,
        collector_kwargs={} if n_envs == 1 else {"cat_results": "stack"},
        postproc=None if n_envs == 1 else one_row_per_env,
        num_workers_per_collector=n_envs,
        num_collectors=int(c.num_workers),
        sync=bool(c.sync),
        ray_init_config=ray_init_config(cfg),
        remote_configs={"num_cpus": float(cfg.ray.num_cpus_per_worker), "max_restarts": 0},
    )
    coll.set_seed(int(cfg.seed) + frames_done)
    coll.update_policy_weights_()
    return coll
