"""What a training job is built from: the networks' spec, the agents, the collector of each stage, the evaluator."""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig
from torchrl.collectors import Collector, MultiAsyncCollector, MultiCollector, MultiSyncCollector

from auv_torchrl.agents.sac import NetSpec, SACAgents
from auv_torchrl.envs import EnvFactory
from auv_torchrl.training.factories import policy_factory


def net_spec(cfg: DictConfig) -> NetSpec:
    m = cfg.model
    return NetSpec(
        n_agents=int(cfg.env.n_agents),
        image_size=int(cfg.env.camera.size),
        cnn_channels=None if m.cnn_channels is None else tuple(m.cnn_channels),
        mlp_cells=None if m.mlp_cells is None else tuple(m.mlp_cells),
        position_scale=float(m.position_scale),
        height_scale=None if m.get("height_scale") is None else float(m.height_scale),
    )


def make_agents(cfg: DictConfig, device="cpu") -> SACAgents:
    a = cfg.algo
    return SACAgents(
        net_spec(cfg),
        lr=a.lr,
        gamma=a.gamma,
        tau=a.tau,
        alpha_init=a.alpha_init,
        target_entropy=a.target_entropy,
        min_alpha=a.min_alpha,
        max_alpha=a.max_alpha,
        front_bias=float(a.get("front_bias", 0.0)),
        actor_ema=a.get("actor_ema"),
        device=device,
    )


def collector_stage(cfg: DictConfig, cfg_container: dict, frames_done: int) -> tuple[dict, int]:
    """The workers' config and the frame count their collector stops at: the start stage
    (collector.start_intensity, until collector.start_frames) while frames_done is below it, else the run's;
    with collector.flip_current_v, the workers' current.flip_v_prob."""
    c = cfg.collector
    if float(c.flip_current_v) > 0:  # the workers' episodes only: the evaluator keeps cfg_container's current
        current = {**cfg_container["current"], "flip_v_prob": float(c.flip_current_v)}
        cfg_container = {**cfg_container, "current": current}
    start = int(c.start_frames)
    if frames_done >= start:
        return cfg_container, int(c.total_frames)
    current = {**cfg_container["current"], "intensity": float(c.start_intensity), "intensity_range": None}
    return {**cfg_container, "current": current}, start


def make_collector(cfg: DictConfig, actor, cfg_container: dict, frames_done: int):
    c = cfg.collector
    if c.backend == "ray":
        from auv_torchrl.training.ray_collector import make_ray_collector

        return make_ray_collector(cfg, actor, cfg_container, frames_done)
    cfg_container, until = collector_stage(cfg, cfg_container, frames_done)
    remaining = max(until - frames_done, int(c.frames_per_batch))
    random_left = max(int(cfg.algo.init_random_frames) - frames_done, 0)
    kw = dict(
        frames_per_batch=int(c.frames_per_batch),
        total_frames=remaining,
        init_random_frames=random_left or None,
    )
    sync = bool(c.sync)
    if int(c.num_workers) == 1 and sync:
        coll = Collector(EnvFactory(cfg_container, threads=1)(), actor, **kw)
    else:
        from torchrl.weight_update import SharedMemWeightSyncScheme

        envs = [EnvFactory(cfg_container, threads=1)] * int(c.num_workers)
        kw["weight_sync_schemes"] = {"policy": SharedMemWeightSyncScheme(atomic=True)}
        if sync:
            coll = MultiSyncCollector(envs, actor, cat_results="stack", **kw)
        else:
            coll = MultiAsyncCollector(envs, actor, **kw)
    coll.set_seed(int(cfg.seed) + frames_done)
    return coll


def start_collector(cfg: DictConfig, actor, cfg_container: dict, frames_done: int):
    """A collector (`make_collector`), its iterator and its worker pids (none for an in-process one)."""
    coll = make_collector(cfg, actor, cfg_container, frames_done)
    return coll, iter(coll), [p.pid for p in getattr(coll, "procs", [])]


def shutdown_collector(collector) -> None:
    """Stop the collector's workers; a RayCollector also stops the private Ray instance it started (its
    ray.address=null), and only disconnects from a cluster it joined."""
    if isinstance(collector, MultiCollector):
        collector.shutdown(raise_on_error=False)
    else:  # Collector; or AUVRayCollector (training/ray_collector.py)
        collector.shutdown()


def eval_current(cfg: DictConfig, cfg_container: dict) -> tuple[dict, dict]:
    """The training-time evaluator's config and the intensity its JSON records: eval.intensity where set,
    else the run's own current (its intensity, or its intensity_range)."""
    if cfg.eval.get("intensity") is not None:
        inten = float(cfg.eval.intensity)
        current = {**cfg_container["current"], "intensity": inten, "intensity_range": None}
        return {**cfg_container, "current": current}, {"intensity": inten}
    rng = cfg.current.get("intensity_range")
    if rng is None:
        return cfg_container, {"intensity": cfg.current.intensity}
    return cfg_container, {"intensity": None, "intensity_range": [float(x) for x in rng]}


def make_evaluator(cfg: DictConfig, cfg_container: dict, run_dir: Path):
    """The training-time evaluator (held-out episodes at eval_current), or None with eval.every_frames=0."""
    if int(cfg.eval.every_frames) <= 0:
        return None
    from auv_torchrl.training.evaluator import TrainEvaluator

    container, intensity = eval_current(cfg, cfg_container)
    return TrainEvaluator(
        container,
        policy_factory(net_spec(cfg)),
        seed=int(cfg.seed) + int(cfg.eval.seed_offset),
        episodes=int(cfg.eval.episodes),
        max_steps=int(cfg.env.max_steps),
        out_dir=run_dir / "eval",
        intensity=intensity,
        video=bool(cfg.eval.video) or cfg.logger.backend == "wandb",
    )
