"""What a training job reports while it runs: the time per phase, the progress bar and progress.json, the
logger's train/ and eval/ scalars."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

from tqdm import tqdm

from auv_torchrl.training.logging import log_eval_table, log_eval_video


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


def progress_bar(total: int, initial: int) -> tqdm:
    """Frames done of `total`; TQDM_DISABLE=1 (tqdm's own switch) or AUV_NO_PROGRESS=1 turns it off."""
    return tqdm(
        total=total,
        initial=initial,
        unit="frames",
        dynamic_ncols=True,
        mininterval=1.0,
        disable=os.environ.get("AUV_NO_PROGRESS") == "1" or os.environ.get("TQDM_DISABLE") == "1",
    )


def fmt(x) -> str:
    return "-" if x is None else f"{x:.2f}"


def write_json(path: Path, obj: dict) -> None:
    """Atomic: a reader never sees half a file."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(obj, indent=2))
    os.replace(tmp, path)


def train_episode_success(batch) -> float | None:
    """The success rate over the AUVs of the training episodes that ended in `batch`; None if none ended."""
    done = batch.get(("next", "done")).reshape(-1)
    if not bool(done.any()):
        return None
    succ = batch.get(("next", "agents", "info", "success")).reshape(done.shape[0], -1)
    return float(succ[done].float().mean())


def log_train(logger, state: dict, metrics: dict, fps: float, seconds: dict) -> None:
    step = state["frames"]
    logger.log_scalar("train/frames_per_s", fps, step=step)
    for phase, sec in seconds.items():
        logger.log_scalar(f"train/seconds/{phase}", sec, step=step)
    logger.log_scalar("train/updates", state["updates"], step=step)
    logger.log_scalar("train/wall_seconds", state["train_seconds"], step=step)
    if state["last_success"] is not None:
        logger.log_scalar("train/episode_success", state["last_success"], step=step)
    for key, val in metrics.items():
        for i, v in enumerate(val.reshape(-1).tolist()):
            logger.log_scalar(f"train/auv{i + 1}/{key}", v, step=step)


def log_eval(logger, res: dict) -> None:
    if logger is None:
        return
    step = res["frames"]
    logger.log_scalar("eval/mean_success_rate", res["mean_success_rate"], step=step)
    if res.get("train_seconds") is not None:  # the learning curve against the run's wall time
        logger.log_scalar("eval/train_seconds", res["train_seconds"], step=step)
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
