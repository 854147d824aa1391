"""The training job: collectors -> compact replay -> per-agent SAC updates, with evaluation, logging, checkpoints.

`train(cfg, run_dir)` runs one job in `run_dir` (Hydra's output dir, or the resumed run's dir).
"""

from __future__ import annotations

import json
import os
import shutil
import time
from dataclasses import asdict
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf
from torchrl.checkpoint import Checkpoint, GlobalRNGState, RunCheckpointer
from torchrl.collectors import Collector, MultiAsyncCollector, MultiCollector, MultiSyncCollector
from tqdm import tqdm

from auv_torchrl.agents.policy_io import save_policy
from auv_torchrl.agents.sac import NetSpec, SACAgents
from auv_torchrl.errors import CheckpointError
from auv_torchrl.training.factories import build_env, env_factory, policy_factory
from auv_torchrl.training.logging import log_eval_table, log_eval_video, make_logger, restore_wandb_mode
from auv_torchrl.training.memory import retain_freed_memory
from auv_torchrl.training.replay import CompactReplay
from auv_torchrl.training.validate import check_config
from auv_torchrl.training.workers import WorkerDied, WorkerWatch, pid_alive, worker_error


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


def make_agents(cfg: DictConfig) -> SACAgents:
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
        coll = Collector(env_factory(cfg_container), actor, **kw)
    else:
        from torchrl.weight_update import SharedMemWeightSyncScheme

        envs = [_EnvFn(cfg_container)] * int(c.num_workers)
        kw["weight_sync_schemes"] = {"policy": SharedMemWeightSyncScheme(atomic=True)}
        if sync:
            coll = MultiSyncCollector(envs, actor, cat_results="stack", **kw)
        else:
            coll = MultiAsyncCollector(envs, actor, **kw)
    coll.set_seed(int(cfg.seed) + frames_done)
    return coll


def _start_collector(cfg: DictConfig, actor, cfg_container: dict, frames_done: int):
    """A collector (`make_collector`), its iterator and its worker pids (none for an in-process one)."""
    coll = make_collector(cfg, actor, cfg_container, frames_done)
    return coll, iter(coll), [p.pid for p in getattr(coll, "procs", [])]


class _EnvFn:
    """Picklable env factory of a collector worker."""

    def __init__(self, cfg_container: dict):
        self.cfg_container = cfg_container

    def __call__(self):
        return env_factory(self.cfg_container)


def _write_json(path: Path, obj: dict) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(obj, indent=2))
    os.replace(tmp, path)


def _train_episode_success(batch) -> float | None:
    done = batch.get(("next", "done")).reshape(-1)
    if not bool(done.any()):
        return None
    succ = batch.get(("next", "agents", "info", "success")).reshape(done.shape[0], -1)
    return float(succ[done].float().mean())


def train(cfg: DictConfig, run_dir: str | Path, resume_path: str | Path | None = None) -> dict:
    """Run (or continue from `resume_path`, a checkpoint or rotation dir) one training job in `run_dir`."""
    check_config(cfg)
    torch.set_num_threads(int(cfg.collector.torch_threads))
    retain_freed_memory()  # no page faults on each update's re-allocated activations (training/memory.py)
    torch.manual_seed(int(cfg.seed))
    agents = make_agents(cfg)
    if resume_path is None and cfg.get("init_from"):  # before the run dir exists: a bad one leaves nothing
        load_init_agents(agents, cfg.init_from)
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    cfg_container = OmegaConf.to_container(cfg, resolve=True)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    ckpt_dir = run_dir / "checkpoints"

    scratch = Path(cfg.buffer.scratch_dir or run_dir / "replay")
    if scratch.exists():  # a previous (killed) process's memmaps: the checkpoint holds the buffer to restore
        shutil.rmtree(scratch)
    replay = CompactReplay(
        int(cfg.buffer.size), int(cfg.algo.batch_size), scratch, compact=bool(cfg.buffer.compact)
    )
    state = {"frames": 0, "updates": 0, "episodes": 0, "last_success": None, "last_eval": None}
    logger_state = None
    if resume_path is not None:
        try:
            if "logger" in Checkpoint.manifest(resume_path)["components"]:
                logger_state = Checkpoint.read_component(resume_path, "logger")
        except Exception as exc:
            raise CheckpointError(f"checkpoint {resume_path} is missing or corrupt: {exc}") from None
    logger, saved_mode = make_logger(cfg, run_dir, cfg_container, logger_state)
    ckpt = Checkpoint(
        config=OmegaConf.to_container(cfg, resolve=False),
        agents=agents,
        **agents.optimizers,
        run_state=state,
        rng=GlobalRNGState(),
    )
    if bool(cfg.checkpoint.save_buffer):
        ckpt.register("replay_buffer", replay)
    if logger is not None:
        ckpt.register("logger", logger)
    runner = RunCheckpointer(
        ckpt,
        directory=ckpt_dir,
        interval=int(cfg.checkpoint.every_frames),
        keep_last=int(cfg.checkpoint.keep),
        resume_path=resume_path,
        optional=("logger", "replay_buffer"),
    )
    if resume_path is not None:
        try:
            runner.restore()
        except Exception as exc:
            raise CheckpointError(f"cannot restore checkpoint {runner.resume_path}: {exc}") from None
        runner.rotation.directory = ckpt_dir  # keep saving in this run's checkpoints/

    spec = net_spec(cfg)
    rng = cfg.current.get("intensity_range")
    intensity = (
        {"intensity": cfg.current.intensity}
        if rng is None
        else {"intensity": None, "intensity_range": [float(x) for x in rng]}
    )
    evaluator = None
    if int(cfg.eval.every_frames) > 0:
        from auv_torchrl.training.evaluator import TrainEvaluator

        evaluator = TrainEvaluator(
            cfg_container,
            policy_factory(spec),
            seed=int(cfg.seed) + int(cfg.eval.seed_offset),
            episodes=int(cfg.eval.episodes),
            max_steps=int(cfg.env.max_steps),
            out_dir=run_dir / "eval",
            intensity=intensity,
            video=bool(cfg.eval.video) or cfg.logger.backend == "wandb",
        )
    collector = None
    total = int(cfg.collector.total_frames)
    t_start, frames_start = time.perf_counter(), state["frames"]
    bar = tqdm(
        total=total,
        initial=state["frames"],
        unit="frames",
        dynamic_ncols=True,
        mininterval=1.0,
        disable=os.environ.get("AUV_NO_PROGRESS") == "1",
    )
    next_eval = (
        (state["frames"] // int(cfg.eval.every_frames) + 1) * int(cfg.eval.every_frames)
        if evaluator
        else None
    )
    next_log = state["frames"] + int(cfg.logger.log_every_frames)
    metrics: dict = {}
    updates_per_batch = int(cfg.algo.updates_per_batch)
    # algo.critic_warmup_updates: the run's first updates train the critics only (a warm start's new setting)
    warmup_updates = int(cfg.algo.critic_warmup_updates)
    clock = PhaseClock()
    watch = WorkerWatch()  # a worker's death interrupts the waits on the collector
    try:
        state_pids = []
        if state["frames"] < total:
            collector, it, state_pids = _start_collector(cfg, agents.actor, cfg_container, state["frames"])
        while state["frames"] < total:
            watch.pids = state_pids
            try:
                with watch.armed():
                    batch = next(it)
            except StopIteration:  # the start stage ended (collector.start_frames): the run's own current
                if state["frames"] >= total:
                    break
                _shutdown(collector)
                collector = None
                collector, it, state_pids = _start_collector(
                    cfg, agents.actor, cfg_container, state["frames"]
                )
                continue
            except Exception as exc:
                raise worker_error(state_pids, exc) from None
            clock.lap("collect")
            n = batch.numel()
            state["frames"] += n
            replay.extend(batch)
            clock.lap("replay")
            succ = _train_episode_success(batch)
            if succ is not None:
                state["last_success"] = succ
            if state["frames"] >= int(cfg.algo.init_random_frames) and len(replay) >= int(
                cfg.algo.batch_size
            ):
                for _ in range(updates_per_batch):
                    sample = replay.sample()
                    clock.lap("replay")
                    metrics = agents.update(sample, actor=state["updates"] >= warmup_updates)
                    state["updates"] += 1
                    clock.lap("update")
                if not all(pid_alive(p) for p in state_pids):  # the update would wait 60 s for its ack
                    raise worker_error(state_pids, RuntimeError("a worker died during the updates"))
                try:
                    with watch.armed():
                        collector.update_policy_weights_()
                except WorkerDied as exc:
                    raise worker_error(state_pids, exc) from None
                clock.lap("weights")
            if evaluator is not None:
                res = evaluator.poll()
                if res is not None:
                    _log_eval(logger, res)
                    state["last_eval"] = res["mean_success_rate"]
                if state["frames"] >= next_eval and evaluator.trigger(agents.actor, state["frames"]):
                    next_eval += int(cfg.eval.every_frames)
                clock.lap("eval")
            fps = (state["frames"] - frames_start) / max(time.perf_counter() - t_start, 1e-9)
            if logger is not None and state["frames"] >= next_log:
                _log_train(logger, state, metrics, fps, clock.seconds)
                next_log += int(cfg.logger.log_every_frames)
            bar.update(n)
            bar.set_postfix(
                fps=f"{fps:.0f}",
                success=_fmt(state["last_success"]),
                eval=_fmt(state["last_eval"]),
                refresh=False,
            )
            _write_json(
                run_dir / "progress.json",
                {
                    "frames": state["frames"],
                    "updates": state["updates"],
                    "frames_per_s": round(fps, 2),
                    "collector_pids": state_pids,
                    "seconds": {k: round(v, 2) for k, v in clock.seconds.items()},
                },
            )
            clock.lap("other")
            runner.save(state["frames"])
            clock.lap("checkpoint")
        final = None
        if evaluator is not None:
            while evaluator.pending:  # the round in flight, then one round on the final weights
                res = evaluator.wait(timeout=600)
                if res is not None:
                    _log_eval(logger, res)
            if evaluator.trigger(agents.actor, state["frames"]):
                final = evaluator.wait(timeout=3600)
                if final is not None:
                    _log_eval(logger, final)
                    state["last_eval"] = final["mean_success_rate"]
        runner.save(state["frames"], force=True)
        save_policy(
            run_dir / "policy.pt",
            agents.actor,
            spec,
            meta={"frames": state["frames"], "updates": state["updates"], "env": cfg_container["env"]},
        )
        summary = {
            "frames": state["frames"],
            "updates": state["updates"],
            "final_eval": final,
            "run_dir": str(run_dir),
        }
        _write_json(run_dir / "summary.json", summary)
        return summary
    finally:
        bar.close()
        if collector is not None:
            _shutdown(collector)
        watch.close()
        if evaluator is not None:
            evaluator.shutdown()
        if logger is not None:
            logger.shutdown()
        restore_wandb_mode(saved_mode)


def _shutdown(collector) -> None:
    if isinstance(collector, MultiCollector):
        collector.shutdown(raise_on_error=False)
    else:
        collector.shutdown()


def _fmt(x) -> str:
    return "-" if x is None else f"{x:.2f}"


class PhaseClock:
    """Wall seconds of this process's training loop per phase: `lap(phase)` books the time since the last lap.

    collect: waiting for the collector's batch (with collector.sync the workers step only while the learner waits);
    replay: writing and sampling the buffer; update: SAC gradient steps; weights: the policy sent to the
    workers; eval: polling and starting the training-time evaluator; checkpoint; other: logs and progress."""

    PHASES = ("collect", "replay", "update", "weights", "eval", "checkpoint", "other")

    def __init__(self):
        self.seconds = dict.fromkeys(self.PHASES, 0.0)
        self._last = time.perf_counter()

    def lap(self, phase: str) -> None:
        now = time.perf_counter()
        self.seconds[phase] += now - self._last
        self._last = now


def _log_train(logger, state: dict, metrics: dict, fps: float, seconds: dict) -> None:
    step = state["frames"]
    logger.log_scalar("train/frames_per_s", fps, step=step)
    for phase, sec in seconds.items():
        logger.log_scalar(f"train/seconds/{phase}", sec, step=step)
    logger.log_scalar("train/updates", state["updates"], step=step)
    if state["last_success"] is not None:
        logger.log_scalar("train/episode_success", state["last_success"], step=step)
    for key, val in metrics.items():
        for i, v in enumerate(val.reshape(-1).tolist()):
            logger.log_scalar(f"train/auv{i + 1}/{key}", v, step=step)


def _log_eval(logger, res: dict) -> None:
    if logger is None:
        return
    step = res["frames"]
    logger.log_scalar("eval/mean_success_rate", res["mean_success_rate"], step=step)
    for i, a in enumerate(res["per_agent"]):
        for k in (
            "success_rate",
            "collisions",
            "mean_vertical_error",
            "mean_lateral_error",
            "pipe_in_view",
            "mean_steps",
        ):
            logger.log_scalar(f"eval/auv{i + 1}/{k}", a[k], step=step)
    log_eval_table(logger, res)
    log_eval_video(logger, res)


def resolve_resume(path: str | Path) -> Path:
    """RUN_DIR (or its checkpoints/, or one checkpoint) -> the newest checkpoint; CheckpointError naming a missing
    or corrupt one (a corrupt newest checkpoint is an error, not silently skipped)."""
    p = Path(path)
    if Checkpoint.is_checkpoint(p):
        return p
    for rot in (p / "checkpoints", p):
        if not rot.is_dir():
            continue
        entries = sorted(c for c in rot.iterdir() if c.name.startswith("checkpoint-"))
        if not entries:
            continue
        newest = entries[-1]
        try:
            Checkpoint.manifest(newest)
        except Exception as exc:
            raise CheckpointError(f"checkpoint {newest} is corrupt: {exc}") from None
        return newest
    raise CheckpointError(f"no checkpoint found at {p} (expected {p / 'checkpoints'})")


def load_agents(agents, path: str | Path) -> Path:
    """Load the agents (networks, target critics, temperatures) of a checkpoint into `agents`; optimizers, replay
    and counters are not touched. `path`: a run dir, its checkpoints/ or one checkpoint. Returns the checkpoint;
    CheckpointError names a missing, unreadable or ill-fitting one (callers prefix the key that asked)."""
    ckpt = resolve_resume(path)
    try:
        state = Checkpoint.read_component(ckpt, "agents")
    except Exception as exc:
        raise CheckpointError(f"cannot read the agents of {ckpt}: {exc}") from None
    try:
        agents.load_state_dict(state)
    except RuntimeError as exc:  # missing keys or other shapes: another camera size, AUV count or model
        first = str(exc).strip().splitlines()
        detail = "; ".join(line.strip() for line in first[1:3]) or first[0]
        raise CheckpointError(
            f"the agents of {ckpt} do not fit this run's networks "
            f"(env.camera.size, env.n_agents and model.* must match): {detail}"
        ) from None
    return ckpt


def load_init_agents(agents, path: str | Path) -> Path:
    """`init_from`: another run's agents into a fresh run (load_agents, errors prefixed `init_from:`)."""
    try:
        return load_agents(agents, path)
    except CheckpointError as exc:
        raise CheckpointError(f"init_from: {exc}") from None


__all__ = [
    "train",
    "resolve_resume",
    "load_agents",
    "load_init_agents",
    "make_agents",
    "net_spec",
    "asdict",
    "build_env",
]
