"""Evaluation during training: torchrl `Evaluator(backend="process")`, per-AUV metrics of `auv-eval`.

The evaluator's worker process plays `eval.episodes` whole episodes per round with the latest weights (greedy
moves), episode k after `env.set_seed(seed + k)` as `auv_torchrl.evaluation.evaluate_policy` does. Its
trajectories come back to the learner, where `evaluation.episode_record` and `evaluation.summarize` make the
per-AUV metrics and end reasons: the same JSON schema as auv-eval, plus "frames" and "train_seconds" (the
run's wall time at the round's weights, resumed parts summed: a learning curve against wall time). Results are polled without
blocking collection and written to run_dir/eval/step_<frames>.json.
"""

from __future__ import annotations

import sys
import threading
import time
from contextlib import contextmanager
from functools import partial
from pathlib import Path

import numpy as np
from tensordict import TensorDictBase
from torchrl.collectors import Evaluator
from torchrl.envs.utils import ExplorationType

from auv_torchrl import evaluation
from auv_torchrl.training.factories import eval_env_factory


def split_episodes(batch: TensorDictBase) -> list[TensorDictBase]:
    """A padded [K, T] batch with ("collector", "mask") -> K trajectories."""
    mask = batch.get(("collector", "mask")).reshape(batch.shape[0], -1)
    return [batch[i, : int(mask[i].sum())] for i in range(batch.shape[0]) if int(mask[i].sum())]


class _Summary:
    """metrics_fn of the Evaluator: keeps the last round's episode records, its eval dict and, with video,
    episode 0's camera tiles (read by TrainEvaluator)."""

    def __init__(self, seed: int, video: bool = False):
        self.seed = seed
        self.video = video
        self.records: list[dict] = []
        self.last: dict | None = None
        self.last_tiles: np.ndarray | None = None

    def __call__(self, batch: TensorDictBase) -> dict:
        trajs = split_episodes(batch)
        self.records = [evaluation.episode_record(t) for t in trajs]
        summary = evaluation.summarize(self.records)
        self.last = {"episodes": summary.pop("episodes"), "seed": int(self.seed), "route_seeds": "held-out"}
        self.last.update(summary)
        if self.video:
            self.last_tiles = evaluation.camera_tiles(trajs[0], zoom=4) if trajs else None
        out = {"mean_success_rate": self.last["mean_success_rate"]}
        for i, a in enumerate(self.last["per_agent"]):
            out[f"auv{i + 1}/success_rate"] = a["success_rate"]
            out[f"auv{i + 1}/mean_vertical_error"] = a["mean_vertical_error"]
            out[f"auv{i + 1}/mean_lateral_error"] = a["mean_lateral_error"]
            out[f"auv{i + 1}/collisions"] = a["collisions"]
        return out


class TrainEvaluator:
    """Non-blocking evaluation rounds in one worker process; JSON per round."""

    def __init__(
        self,
        cfg_container: dict,
        policy_factory,
        *,
        seed: int,
        episodes: int,
        max_steps: int,
        out_dir: Path,
        intensity: dict,
        video: bool = False,
    ):
        self.out_dir = Path(out_dir)
        self.summary = _Summary(seed, video=video)
        self.intensity = intensity
        self.evaluator = Evaluator(
            partial(eval_env_factory, cfg_container, seed, episodes),
            policy_factory=policy_factory,
            num_trajectories=episodes,
            max_steps=max_steps,
            frames_per_batch=1,
            backend="process",
            exploration_type=ExplorationType.DETERMINISTIC,
            metrics_fn=self.summary,
            dump_video=False,
            busy_policy="skip",
            collector_kwargs={"traj_format": "padded"},
        )
        self._frames_pending: int | None = None
        self._seconds_pending: float | None = None

    def trigger(self, actor, frames: int, train_seconds: float | None = None) -> bool:
        """A round on `actor`'s weights as of `frames`; its JSON records the run's `train_seconds` then."""
        if self.evaluator.pending:
            return False
        ok = self.evaluator.trigger_eval(actor, step=int(frames))
        if ok:
            self._frames_pending, self._seconds_pending = int(frames), train_seconds
        return ok

    def poll(self, timeout: float = 0) -> dict | None:
        res = self.evaluator.poll(timeout=timeout)
        return None if res is None else self._write(res)

    def wait(self, timeout: float | None = None) -> dict | None:
        res = self.evaluator.wait(timeout=timeout)
        return None if res is None else self._write(res)

    @property
    def pending(self) -> bool:
        return self.evaluator.pending

    def _write(self, res: dict) -> dict:
        frames = int(res.get("eval/step", self._frames_pending or 0))
        out = {"policy": "checkpoint", **self.intensity, **self.summary.last, "frames": frames}
        if self._seconds_pending is not None:
            out["train_seconds"] = round(self._seconds_pending, 1)
        evaluation.write_json(out, self.out_dir / f"step_{frames}.json")
        if self.summary.last_tiles is not None:  # episode 0 through the AUVs' cameras, beside the JSON
            gif = evaluation.write_gif(list(self.summary.last_tiles), self.out_dir / f"step_{frames}.gif")
            out = {**out, "video": str(gif)}
        return out

    def threads(self) -> list[threading.Thread]:
        """torchrl's threads behind the evaluator, once started (private names: docs/ARCHITECTURE.md)."""
        ev = self.evaluator
        return [t for t in (ev._async_thread, getattr(ev._backend, "_thread", None)) if t is not None]

    def shutdown(self) -> None:
        """Stop the worker. A round in flight (the job stops mid-round) is cut short: torchrl's evaluator
        thread then raises as its worker goes, and that error is one line here, not a traceback."""
        threads = [t for t in self.threads() if t.is_alive()]
        if not (self.evaluator.pending and threads):
            self.evaluator.shutdown()
            return
        with errors_of(threads) as caught:
            end = time.monotonic() + 15
            while any(t.is_alive() for t in threads) and time.monotonic() < end:
                self.evaluator.shutdown(timeout=1.0)  # again: a worker still starting is stopped once up
        ended = "; ".join(caught) or (
            "it ended" if not any(t.is_alive() for t in threads) else "it still runs"
        )
        print(f"auv-train: the evaluation round at {self._frames_pending} frames was cut short as the job "
              f"stopped (its thread: {ended}); it has no eval JSON", file=sys.stderr, flush=True)  # fmt: skip


@contextmanager
def errors_of(threads):
    """While entered, an uncaught exception in one of `threads` is kept in the yielded list (one line each)
    instead of printed; other threads' go to the hook as before. The hook stays while one of them runs on."""
    caught: list[str] = []
    previous = threading.excepthook

    def hook(args) -> None:
        if args.thread in threads:
            caught.append(
                f"{args.exc_type.__name__}: {(str(args.exc_value).strip().splitlines() or [''])[0]}"
            )
        else:
            previous(args)

    threading.excepthook = hook
    try:
        yield caught
    finally:
        if threading.excepthook is hook and not any(t.is_alive() for t in threads):
            threading.excepthook = previous
