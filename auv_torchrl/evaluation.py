"""One evaluation path: play an episode, turn its trajectory into a record, reduce records to the eval dict.

`play_episode` plays one episode through `env.rollout` after `env.set_seed(seed)`; `episode_record` turns any
one-episode trajectory [T] (that rollout, or one trajectory of the training-time torchrl Evaluator) into its
per-agent record; `summarize` reduces records to the per-agent metrics and end reasons of the eval JSON
(docs/ARCHITECTURE.md). auv-eval, the training-time evaluator and checkpoint selection (which reads auv-eval's
JSON) all go through these. `evaluate_policy(env, policy, episodes, seed)` plays episode k after
`env.set_seed(seed + k)`; callers pass `seed = cfg.seed + cfg.eval.seed_offset` so evaluation routes and
currents never coincide with training ones (docs/BASELINES.md).
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDictBase

from auv_torchrl.errors import ConfigError
from auv_torchrl.eval_schema import END_REASONS, PER_AGENT_KEYS, TOP_KEYS, wilson_interval

# A bound for env.rollout only: the env's own time limit (env.max_steps) ends every episode before it.
MAX_EPISODE_STEPS = 10_000
INFO = ("next", "agents", "info")
POSITION = ("agents", "observation", "position")
PIXELS = ("agents", "observation", "pixels")


def play_episode(env, policy, seed: int) -> TensorDictBase:
    """One whole episode after env.set_seed(seed): the trajectory [T] of env.rollout (env left at its end)."""
    env.set_seed(int(seed))
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset()
    with torch.no_grad():
        return env.rollout(MAX_EPISODE_STEPS, policy, break_when_any_done=True, auto_reset=True)


def episode_record(traj: TensorDictBase) -> dict:
    """One episode's trajectory [T] -> per-agent numpy arrays over the steps each agent was running.

    "success", "collision", "lost", "timeout": how it ended (at most one each); "steps"; the sums
    "abs_vertical", "abs_lateral", "in_view".
    """
    alive = traj.get(("agents", "alive")).reshape(traj.shape[0], -1).cpu().numpy().astype(bool)

    def per_step(key) -> np.ndarray:
        return traj.get(key).reshape(alive.shape).to(torch.float64).cpu().numpy()

    def ended(key) -> np.ndarray:
        return (alive & per_step(key).astype(bool)).any(0)

    def total(values) -> np.ndarray:
        return np.where(alive, values, 0.0).sum(0)

    return {
        "success": ended((*INFO, "success")),
        "collision": ended((*INFO, "collision")),
        "lost": ended((*INFO, "lost")),
        "timeout": ended(("next", "agents", "truncated")),
        "steps": alive.sum(0).astype(int),
        "abs_vertical": total(np.abs(per_step((*INFO, "vertical_error")))),
        "abs_lateral": total(np.abs(per_step((*INFO, "lateral_error")))),
        "in_view": total(per_step((*INFO, "pipe_in_view"))),
    }


def _per_agent(records: list[dict], i: int) -> dict:
    n_ep = len(records)
    succ = int(sum(bool(e["success"][i]) for e in records))
    steps = sum(int(e["steps"][i]) for e in records)
    lo, hi = wilson_interval(succ, n_ep)
    sums = {k: float(sum(e[k][i] for e in records)) for k in ("abs_vertical", "abs_lateral", "in_view")}
    per_step = {k: (v / steps if steps else 0.0) for k, v in sums.items()}
    return {
        "success_rate": succ / n_ep,
        "ci95": [round(lo, 4), round(hi, 4)],
        "collisions": int(sum(bool(e["collision"][i]) for e in records)),
        "mean_vertical_error": round(per_step["abs_vertical"], 4),
        "mean_lateral_error": round(per_step["abs_lateral"], 4),
        "pipe_in_view": round(per_step["in_view"], 4),
        "mean_steps": round(steps / n_ep, 2),
    }


def _end_reasons(records: list[dict], i: int) -> dict:
    """How many episodes agent i ended in each way; "running": cut off before it was done."""
    row = {k: int(sum(bool(e[k][i]) for e in records)) for k in END_REASONS}
    row["running"] = len(records) - sum(row.values())
    return row


def summarize(records: list[dict]) -> dict:
    """Episode records -> "episodes", "per_agent" (docs/BASELINES.md), "mean_success_rate", "end_reasons"."""
    n = len(records[0]["success"])
    per_agent = [_per_agent(records, i) for i in range(n)]
    return {
        "episodes": len(records),
        "per_agent": per_agent,
        "mean_success_rate": round(float(np.mean([a["success_rate"] for a in per_agent])), 4),
        "end_reasons": [_end_reasons(records, i) for i in range(n)],
    }


def _route_of(env) -> list | None:
    """The current episode's route as [[x, y, z], ...] every ~1 m, z = pipe top, if the env exposes it."""
    from auv_torchrl.envs import unwrap_env

    route_points = getattr(unwrap_env(env), "route_points", None)  # AUVPipelineEnv's (privileged)
    if route_points is None:
        return None
    pts = route_points()
    if len(pts) < 2:
        return None
    keep = np.unique(np.r_[np.arange(0, len(pts), 2), len(pts) - 1])
    return pts[keep, :3].round(3).tolist()


def episode_example(traj: TensorDictBase, env) -> dict:
    """The route (from `env`, still in this episode) and each AUV's track: the start as observed, then its
    position after every step to the mm."""
    start = traj.get(POSITION)[0].cpu().numpy()  # [N, 3]
    after = traj.get(("next", *POSITION)).cpu().numpy().round(3)  # [T, N, 3]
    tracks = [[start[i].tolist(), *after[:, i].tolist()] for i in range(start.shape[0])]
    return {"route": _route_of(env), "agents": tracks}


def camera_tiles(traj: TensorDictBase, zoom: int = 1) -> np.ndarray:
    """What the AUVs' cameras showed at each step, side by side: [T, zoom*H, zoom*N*W, 3] uint8."""
    pix = traj.get(PIXELS).cpu().numpy()  # [T, N, 3, H, W]
    t, n, c, h, w = pix.shape
    tiles = pix.transpose(0, 3, 1, 4, 2).reshape(t, h, n * w, c)
    return tiles.repeat(zoom, axis=1).repeat(zoom, axis=2) if zoom > 1 else tiles


def progress_bar(episodes: int):
    """Episode indices with a tqdm bar on stderr. TQDM_DISABLE (read by tqdm itself) decides when set;
    otherwise the bar shows on a terminal only."""
    from tqdm import tqdm

    quiet = {} if "TQDM_DISABLE" in os.environ else {"disable": None}
    return tqdm(range(episodes), desc="auv-eval", unit="episode", file=sys.stderr, **quiet)


def evaluate_policy(
    env,
    policy,
    episodes: int,
    seed: int,
    record_example: bool = True,
    frames: list | None = None,
    progress: bool = False,
) -> dict:
    """Play `episodes` episodes (episode k after env.set_seed(seed + k)) and return the eval dict.

    The dict holds "episodes", "seed", "per_agent", "mean_success_rate", "end_reasons" and, with
    record_example, "episode_example" (episode 0's route and AUV tracks). auv-eval adds "policy" and
    "intensity". `frames`, if a list, receives episode 0's camera tiles (one [H, N*W, 3] image per step);
    `progress`: a tqdm bar over the episodes.
    """
    if int(episodes) < 1:
        raise ConfigError(f"eval.episodes must be >= 1, got {episodes}")
    records, example = [], None
    for k in progress_bar(int(episodes)) if progress else range(int(episodes)):
        traj = play_episode(env, policy, seed + k)
        records.append(episode_record(traj))
        if k == 0 and record_example:
            example = episode_example(traj, env)
        if k == 0 and frames is not None:
            frames.extend(camera_tiles(traj))
    result = summarize(records)
    result = {"episodes": result.pop("episodes"), "seed": int(seed), **result}
    if record_example:
        result["episode_example"] = example
    return result


def check_result(result: dict) -> None:
    """Raise ValueError if `result` does not follow the eval JSON contract (docs/ARCHITECTURE.md)."""
    missing = [k for k in TOP_KEYS if k not in result]
    if missing:
        raise ValueError(f"eval result lacks {missing}")
    if not result["per_agent"]:
        raise ValueError("eval result has no agents")
    for i, agent in enumerate(result["per_agent"]):
        if set(agent) != set(PER_AGENT_KEYS):
            raise ValueError(f"per_agent[{i}] keys {sorted(agent)} != {sorted(PER_AGENT_KEYS)}")
        lo, hi = agent["ci95"]
        if not 0.0 <= lo <= agent["success_rate"] <= hi <= 1.0:
            raise ValueError(f"per_agent[{i}] ci95 {agent['ci95']} does not bracket {agent['success_rate']}")


def write_gif(frames: list, path: str | os.PathLike, fps: float = 8.0) -> Path:
    """Write camera tiles as a GIF atomically."""
    import imageio.v3 as iio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".gif", dir=path.parent)
    os.close(fd)
    try:
        iio.imwrite(tmp, np.stack(frames), extension=".gif", duration=1000.0 / fps, loop=0)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_json(result: dict, path: str | os.PathLike) -> Path:
    """Write `result` to `path` atomically (temp file in the same folder, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(result, f, indent=1)
            f.write("\n")
        os.chmod(tmp, 0o644)  # mkstemp makes 0600; results are for everyone to read
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def format_table(result: dict) -> str:
    """A short per-agent table for the terminal."""
    head = (
        f"policy={result.get('policy')} intensity={result.get('intensity')} "
        f"episodes={result['episodes']} mean_success={result['mean_success_rate']:.3f}"
    )
    ends = result.get("end_reasons")
    rows = [
        f"{'agent':>5} {'success':>7} {'ci95':>15} {'coll':>4} {'|vert|':>6} {'|lat|':>6} "
        f"{'view':>5} {'steps':>6}" + (f" {'lost':>4} {'t-out':>5}" if ends else "")
    ]
    for i, a in enumerate(result["per_agent"]):
        rows.append(
            f"{i:>5} {a['success_rate']:>7.3f} [{a['ci95'][0]:.3f}, {a['ci95'][1]:.3f}] "
            f"{a['collisions']:>4} {a['mean_vertical_error']:>6.2f} {a['mean_lateral_error']:>6.2f} "
            f"{a['pipe_in_view']:>5.2f} {a['mean_steps']:>6.1f}"
            + (f" {ends[i]['lost']:>4} {ends[i]['timeout']:>5}" if ends else "")
        )
    return "\n".join([head, *rows])
