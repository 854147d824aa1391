"""Evaluation during training: torchrl `Evaluator(backend="process")`, per-AUV metrics of `auv-eval`.

The evaluator's worker process plays `eval.episodes` whole episodes per round with the latest weights (greedy
moves), episode k after `env.set_seed(seed + k)` as `auv_torchrl.evaluation.evaluate_policy` does. Its
trajectories come back to the learner, where `episode_stats` reduces each to the per-episode record of
`evaluation.run_episode` and `evaluation.summarize` makes the per-AUV metrics: the same JSON schema as auv-eval,
plus "frames". Results are polled without blocking collection and written to run_dir/eval/step_<frames>.json.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDictBase
from torchrl.collectors import Evaluator
from torchrl.envs.utils import ExplorationType

from auv_torchrl import evaluation
from auv_torchrl.training.factories import eval_env_factory

INFO = ("next", "agents", "info")


def episode_stats(traj: TensorDictBase) -> dict:
    """One trajectory [T] -> the per-episode record of `evaluation.run_episode` (per-agent numpy arrays)."""
    alive = traj.get(("agents", "alive")).reshape(traj.shape[0], -1).numpy().astype(bool)

    def info(k):
        return traj.get((*INFO, k)).reshape(alive.shape).to(torch.float64).numpy()

    return {
        "success": (alive & info("success").astype(bool)).any(0),
        "collision": (alive & info("collision").astype(bool)).any(0),
        "steps": alive.sum(0).astype(int),
        "abs_vertical": np.where(alive, np.abs(info("vertical_error")), 0.0).sum(0),
        "abs_lateral": np.where(alive, np.abs(info("lateral_error")), 0.0).sum(0),
        "in_view": np.where(alive, info("pipe_in_view"), 0.0).sum(0),
    }


def split_episodes(batch: TensorDictBase) -> list[TensorDictBase]:
    """A padded [K, T] batch with ("collector", "mask") -> K trajectories."""
    mask = batch.get(("collector", "mask")).reshape(batch.shape[0], -1)
    return [batch[i, : int(mask[i].sum())] for i in range(batch.shape[0]) if int(mask[i].sum())]


def summarize_batch(batch: TensorDictBase, seed: int) -> dict:
    eps = [episode_stats(t) for t in split_episodes(batch)]
    per_agent = evaluation.summarize(eps)
    return {
        "episodes": len(eps),
        "seed": int(seed),
        "route_seeds": "held-out",
        "per_agent": per_agent,
        "mean_success_rate": round(float(np.mean([a["success_rate"] for a in per_agent])), 4),
    }


def episode_tiles(traj: TensorDictBase, zoom: int = 4) -> np.ndarray:
    """One trajectory's AUV camera images side by side: [T, zoom*H, zoom*N*W, 3] uint8."""
    pix = traj.get(("agents", "observation", "pixels")).numpy()  # [T, N, 3, H, W]
    tiles = pix.transpose(0, 3, 1, 4, 2)  # [T, H, N, W, 3]
    t, h, n, w, c = tiles.shape
    tiles = tiles.reshape(t, h, n * w, c)
    return tiles.repeat(zoom, axis=1).repeat(zoom, axis=2)


class _Summary:
    """metrics_fn of the Evaluator: keeps the full per-AUV summary of the last round (read by TrainEvaluator)."""

    def __init__(self, seed: int, video: bool = False):
        self.seed = seed
        self.video = video
        self.last: dict | None = None
        self.last_tiles: np.ndarray | None = None

    def __call__(self, batch: TensorDictBase) -> dict:
        self.last = summarize_batch(batch, self.seed)
        if self.video:
            trajs = split_episodes(batch)
            self.last_tiles = episode_tiles(trajs[0]) if trajs else None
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

    def trigger(self, actor, frames: int) -> bool:
        if self.evaluator.pending:
            return False
        ok = self.evaluator.trigger_eval(actor, step=int(frames))
        if ok:
            self._frames_pending = int(frames)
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
        evaluation.write_json(out, self.out_dir / f"step_{frames}.json")
        if self.summary.last_tiles is not None:  # episode 0 through the AUVs' cameras, beside the JSON
            gif = evaluation.write_gif(list(self.summary.last_tiles), self.out_dir / f"step_{frames}.gif")
            out = {**out, "video": str(gif)}
        return out

    def shutdown(self) -> None:
        self.evaluator.shutdown()
