"""The training job: collectors -> compact replay -> per-agent SAC updates, with evaluation, logging, checkpoints.

`train(cfg, run_dir)` runs one job in `run_dir` (Hydra's output dir, or the resumed run's dir): `Experiment`
builds it in named setup steps, then `run()` loops collect -> store -> update -> eval -> report -> checkpoint.
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf

from auv_torchrl.agents.policy_io import save_policy
from auv_torchrl.agents.sac import policy_copy, sync_policy
from auv_torchrl.training.builders import (
    make_agents,
    make_evaluator,
    net_spec,
    shutdown_collector,
    start_collector,
)
from auv_torchrl.training.checkpoints import (
    drop_off_schedule,
    load_init_agents,
    make_checkpointer,
    read_logger_state,
)
from auv_torchrl.training.logging import make_logger, restore_wandb_mode
from auv_torchrl.training.memory import retain_freed_memory
from auv_torchrl.training.preempt import StopOnSignal, signals_blocked
from auv_torchrl.training.progress import (
    PhaseClock,
    fmt,
    log_eval,
    log_train,
    progress_bar,
    train_episode_success,
    write_json,
)
from auv_torchrl.training.replay import CompactReplay
from auv_torchrl.training.validate import check_config, resolve_device
from auv_torchrl.training.workers import WorkerDied, WorkerWatch, pid_alive, worker_error


def train(
    cfg: DictConfig, run_dir: str | Path, resume_path: str | Path | None = None, tags: tuple[str, ...] = ()
) -> dict:
    """Run (or continue from `resume_path`, a checkpoint or rotation dir) one training job in `run_dir`;
    `tags` label its wandb run. On SIGTERM or SIGUSR2 it checkpoints and raises `Preempted`."""
    return Experiment(cfg, run_dir, resume_path, tags).run()


class Experiment:
    """One training job. The setup steps run in this order, which fixes what consumes the RNG when: the seed,
    the networks (and `init_from`), the run dir, the replay, the logger, the checkpoints (a resume restores the
    RNG here), the collectors' policy, the evaluator; the collector starts in `run()`.

    The agents, their optimizers and the sampled batches live on `device`; the replay's storage, the collectors
    and the evaluator on the CPU (their policy on collector.policy_device)."""

    def __init__(self, cfg: DictConfig, run_dir: str | Path, resume_path: str | Path | None = None, tags=()):
        self.cfg = cfg
        self.resume_path = resume_path
        self.tags = tuple(tags)
        self._setup_process()
        self._setup_agents()
        self._setup_run_dir(run_dir)
        self._setup_replay()
        self._setup_logger()
        self._setup_checkpointing()
        self._setup_policy()
        with signals_blocked():  # its process: see training/preempt.py
            self.evaluator = make_evaluator(cfg, self.cfg_container, self.run_dir)

    def _setup_process(self) -> None:
        check_config(self.cfg)
        self.device, how = resolve_device("device", self.cfg.device)
        self.policy_device, _ = resolve_device(
            "collector.policy_device", self.cfg.collector.policy_device, allow_auto=False
        )
        print(f"auv-train: device {self.device} ({how}), collector policy {self.policy_device}", flush=True)
        torch.set_num_threads(int(self.cfg.collector.torch_threads))
        retain_freed_memory()  # no page faults on each update's re-allocated activations (training/memory.py)
        torch.manual_seed(int(self.cfg.seed))

    def _setup_agents(self) -> None:
        self.agents = make_agents(self.cfg, self.device)
        self.spec = net_spec(self.cfg)
        # init_from: before the run dir exists, so a bad one leaves nothing
        if self.resume_path is None and self.cfg.get("init_from"):
            load_init_agents(self.agents, self.cfg.init_from)

    def _setup_run_dir(self, run_dir: str | Path) -> None:
        self.run_dir = Path(run_dir)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.cfg_container = OmegaConf.to_container(self.cfg, resolve=True)
        (self.run_dir / "config.yaml").write_text(OmegaConf.to_yaml(self.cfg, resolve=True))

    def _setup_replay(self) -> None:
        buf = self.cfg.buffer
        scratch = Path(buf.scratch_dir or self.run_dir / "replay")
        if scratch.exists():  # a killed process's memmaps: the checkpoint holds the buffer to restore
            shutil.rmtree(scratch)
        self.replay = CompactReplay(
            int(buf.size),
            int(self.cfg.algo.batch_size),
            scratch,
            compact=bool(buf.compact),
            device=self.device,
        )

    def _setup_logger(self) -> None:
        state = read_logger_state(self.resume_path)
        self.logger, self._wandb_mode = make_logger(
            self.cfg, self.run_dir, self.cfg_container, state, tags=self.tags
        )

    def _setup_checkpointing(self) -> None:
        """The run's counters (checkpointed as run_state, restored in place on a resume) and the checkpointer."""
        self.state = {
            "frames": 0, "updates": 0, "episodes": 0, "last_success": None, "last_eval": None, "train_seconds": 0.0
        }  # fmt: skip
        self.runner = make_checkpointer(
            self.cfg,
            self.agents,
            self.state,
            self.replay,
            self.logger,
            self.run_dir / "checkpoints",
            self.resume_path,
        )

    def _setup_policy(self) -> None:
        """The actor that the collectors run: the learner's own (shared weights) where collector.policy_device
        is the learner's device, else a copy there that `_update` refreshes. The evaluator runs the same, or
        with algo.actor_ema the averaged actors (a copy on collector.policy_device, refreshed per round)."""
        actor, avg, here = self.agents.actor, self.agents.eval_actor, self.policy_device == self.device
        self.policy = actor if here else policy_copy(actor, self.policy_device)
        self.eval_policy = (
            self.policy if avg is actor else avg if here else policy_copy(avg, self.policy_device)
        )

    def run(self) -> dict:
        """Collect until collector.total_frames, then the final evaluation, checkpoint and policy.pt."""
        state = self.state
        self._setup_loop()
        try:
            with StopOnSignal() as self.stop:
                if state["frames"] < self.total:
                    self._start_collector()
                while state["frames"] < self.total:
                    batch = self._collect()
                    if batch is None:  # the start stage ended (collector.start_frames): the run's own current
                        continue
                    n = self._store(batch)
                    if self._ready_to_update():
                        self._update()
                    self._maybe_eval()
                    self._report(n)
                    self._maybe_checkpoint()
                    if self.stop.requested:
                        self._stop()
                summary = self._finish()
                if self.stop.requested:  # during the final round: done, but the caller must stop (requeue)
                    raise self.stop.preempted(self.state["frames"], "(the final one)")
                return summary
        finally:
            self._close()

    def _setup_loop(self) -> None:
        """The loop's own state: frames to reach, fps clock, progress bar, next eval and log, phase clock, and
        the watch on the collector's workers."""
        state = self.state
        self.total = int(self.cfg.collector.total_frames)
        self.resumed_from = state["frames"] if self.resume_path is not None else None
        self.collector, self.pids = None, []
        self._t_start, self._frames_start = time.perf_counter(), state["frames"]
        self._seconds_before = float(state.get("train_seconds") or 0.0)  # the resumed parts' wall time
        self.bar = progress_bar(self.total, state["frames"])
        every = int(self.cfg.eval.every_frames)
        self.next_eval = (state["frames"] // every + 1) * every if self.evaluator else None
        self.next_log = state["frames"] + int(self.cfg.logger.log_every_frames)
        self.metrics: dict = {}
        self.clock = PhaseClock()
        self.watch = WorkerWatch()  # a worker's death interrupts the waits on the collector

    def _start_collector(self) -> None:
        with signals_blocked():  # its workers: see training/preempt.py
            self.collector, self._it, self.pids = start_collector(
                self.cfg, self.policy, self.cfg_container, self.state["frames"]
            )

    def _collect(self):
        """The collector's next batch, or None where its stage ended and the next stage's collector started."""
        self.watch.pids = self.pids
        try:
            with self.watch.armed():
                batch = next(self._it)
        except StopIteration:
            shutdown_collector(self.collector)
            self.collector = None
            self._start_collector()
            return None
        except Exception as exc:
            if self.stop.requested:  # the signal reached the workers too: stop on the last whole step
                self._stop()
            raise worker_error(self.pids, exc) from None
        self.clock.lap("collect")
        return batch

    def _store(self, batch) -> int:
        n = batch.numel()
        self.state["frames"] += n
        self.replay.extend(batch)
        self.clock.lap("replay")
        succ = train_episode_success(batch)
        if succ is not None:
            self.state["last_success"] = succ
        return n

    def _ready_to_update(self) -> bool:
        """Past algo.init_random_frames, with a batch's worth in the replay."""
        algo, frames = self.cfg.algo, self.state["frames"]
        return frames >= int(algo.init_random_frames) and len(self.replay) >= int(algo.batch_size)

    def _update(self) -> None:
        """algo.updates_per_batch SAC updates (the first algo.critic_warmup_updates of the run train the critics
        only), then the new policy to the workers (the learner's actor itself, or its weights copied into the
        collectors' policy on collector.policy_device and sent with torchrl's weight sync)."""
        warmup = int(self.cfg.algo.critic_warmup_updates)
        for _ in range(int(self.cfg.algo.updates_per_batch)):
            sample = self.replay.sample()
            self.clock.lap("replay")
            self.metrics = self.agents.update(sample, actor=self.state["updates"] >= warmup)
            self.state["updates"] += 1
            self.clock.lap("update")
        if not all(pid_alive(p) for p in self.pids):  # the weight update would wait 60 s for its ack
            raise worker_error(self.pids, RuntimeError("a worker died during the updates"))
        weights = None if self.policy is self.agents.actor else sync_policy(self.policy, self.agents.actor)
        try:
            with self.watch.armed():
                self.collector.update_policy_weights_(weights)
        except WorkerDied as exc:
            raise worker_error(self.pids, exc) from None
        self.clock.lap("weights")

    def _maybe_eval(self) -> None:
        """Log a finished evaluation round; start one on the current weights every eval.every_frames."""
        if self.evaluator is None:
            return
        res = self.evaluator.poll()
        if res is not None:
            log_eval(self.logger, res)
            self.state["last_eval"] = res["mean_success_rate"]
        frames = self.state["frames"]
        if frames >= self.next_eval and self._trigger_eval(frames):
            self.next_eval += int(self.cfg.eval.every_frames)
        self.clock.lap("eval")

    def _trigger_eval(self, frames: int) -> bool:
        if self.eval_policy is not self.policy and self.eval_policy is not self.agents.eval_actor:
            sync_policy(self.eval_policy, self.agents.eval_actor)
        with signals_blocked():  # the evaluator's thread may start its worker now: see training/preempt.py
            return self.evaluator.trigger(self.eval_policy, frames, self._train_seconds())

    def _train_seconds(self) -> float:
        """The run's wall time in its loop so far, over all of its resumed parts."""
        return self._seconds_before + time.perf_counter() - self._t_start

    def _report(self, n: int) -> None:
        """The logger's train/ scalars every logger.log_every_frames, the progress bar and progress.json."""
        state = self.state
        state["train_seconds"] = self._train_seconds()
        fps = (state["frames"] - self._frames_start) / max(time.perf_counter() - self._t_start, 1e-9)
        if self.logger is not None and state["frames"] >= self.next_log:
            log_train(self.logger, state, self.metrics, fps, self.clock.seconds)
            self.next_log += int(self.cfg.logger.log_every_frames)
        self.bar.update(n)
        self.bar.set_postfix(
            fps=f"{fps:.0f}", success=fmt(state["last_success"]), eval=fmt(state["last_eval"]), refresh=False
        )
        progress = {
            "frames": state["frames"],
            "resumed_from_frames": self.resumed_from,
            "updates": state["updates"],
            "frames_per_s": round(fps, 2),
            "device": str(self.device),
            "collector_pids": self.pids,
            "train_seconds": round(state["train_seconds"], 1),
            "seconds": {k: round(v, 2) for k, v in self.clock.seconds.items()},
        }
        write_json(self.run_dir / "progress.json", progress)
        self.clock.lap("other")

    def _maybe_checkpoint(self) -> None:
        """A checkpoint on each multiple of checkpoint.every_frames (a preemption's off-schedule one goes first:
        the kept checkpoints do not depend on whether the run was interrupted)."""
        every, frames = int(self.cfg.checkpoint.every_frames), self.state["frames"]
        if frames % every == 0:
            drop_off_schedule(self.run_dir / "checkpoints", every)
            self.runner.save(frames, force=True)
        self.clock.lap("checkpoint")

    def _stop(self) -> None:
        """A signal asked to stop: checkpoint the state as of the last whole step, raise Preempted."""
        frames = self.state["frames"]
        self.runner.exclude = frozenset()  # with the replay: the resumed run goes on with the same buffer
        path = self.runner.save(frames, force=True) or self.runner.rotation.latest()
        raise self.stop.preempted(frames, str(path))

    def _final_eval(self) -> dict | None:
        """The round in flight, then one round on the final weights (its result, or None)."""
        if self.evaluator is None:
            return None
        while self.evaluator.pending:
            res = self._wait_eval(600)
            if res is None:  # no round came back in time: go on without it, never hang here
                break
            log_eval(self.logger, res)
        final = None
        if not self.stop.requested and self._trigger_eval(self.state["frames"]):
            final = self._wait_eval(3600)
            if final is not None:
                log_eval(self.logger, final)
                self.state["last_eval"] = final["mean_success_rate"]
        return final

    def _wait_eval(self, seconds: float) -> dict | None:
        """The evaluator's round, or None after `seconds` or once a signal asked to stop."""
        end = time.monotonic() + seconds
        while time.monotonic() < end and not self.stop.requested:
            res = self.evaluator.wait(timeout=min(5.0, max(end - time.monotonic(), 0.1)))
            if res is not None:
                return res
        return None

    def _finish(self) -> dict:
        state = self.state
        final = self._final_eval()
        self.runner.save(state["frames"], force=True)
        meta = {
            "frames": state["frames"],
            "updates": state["updates"],
            "device": str(self.device),
            "env": self.cfg_container["env"],
        }
        save_policy(self.run_dir / "policy.pt", self.agents.eval_actor, self.spec, meta=meta)
        summary = {
            "frames": state["frames"],
            "resumed_from_frames": self.resumed_from,
            "updates": state["updates"],
            "final_eval": final,
            "device": str(self.device),
            "run_dir": str(self.run_dir),
        }
        write_json(self.run_dir / "summary.json", summary)
        return summary

    def _close(self) -> None:
        self.bar.close()
        if self.collector is not None:
            shutdown_collector(self.collector)
        self.watch.close()
        if self.evaluator is not None:
            self.evaluator.shutdown()
        if self.logger is not None:
            self.logger.shutdown()
        restore_wandb_mode(self._wandb_mode)
