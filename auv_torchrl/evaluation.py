"""Rollout metrics for any policy on the TorchRL env, and the eval JSON writer (no Hydra needed here).

`evaluate_policy(env, policy, episodes, seed)` is what `auv-eval` and the training-time `Evaluator` call.
Episode k is played after `env.set_seed(seed + k)`; callers pass `seed = cfg.seed + cfg.eval.seed_offset`
so evaluation routes and currents never coincide with training ones (docs/BASELINES.md).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDictBase
from torchrl.envs.utils import step_mdp

from auv_torchrl.errors import ConfigError
from auv_torchrl.eval_schema import END_REASONS, PER_AGENT_KEYS, TOP_KEYS

Z95 = 1.959963984540054  # two-sided 95% normal quantile


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion; (0, 1) when n == 0."""
    if n <= 0:
        return 0.0, 1.0
    if not 0 <= successes <= n:
        raise ValueError(f"successes={successes} outside [0, n={n}]")
    p = successes / n
    z2 = z * z
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / denom
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return lo, hi


def _reset_policy(policy) -> None:
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset()


def _np(td: TensorDictBase, key) -> np.ndarray:
    return td.get(key).detach().cpu().numpy().reshape(-1)


def _route_of(env) -> list | None:
    """The current episode's route as [[x, y, z], ...] every ~1 m, z = pipe top, if the env exposes it."""
    from auv_torchrl.envs import unwrap_env

    env = unwrap_env(env)
    route = getattr(type(env), "route", None) and env.route  # AUVPipelineEnv.route (privileged)
    if route is None:
        return None
    pts = np.asarray(getattr(route, "points", route), dtype=float)
    if pts.ndim != 2 or pts.shape[0] < 2:
        return None
    if pts.shape[1] == 2:
        top = float(getattr(getattr(env, "task", None), "pipe_top", 0.0))
        pts = np.column_stack([pts, np.full(len(pts), top)])
    keep = np.unique(np.r_[np.arange(0, len(pts), 2), len(pts) - 1])
    return pts[keep, :3].round(3).tolist()


def _tile(td: TensorDictBase) -> np.ndarray:
    """The AUVs' camera images side by side, [H, N*W, 3] uint8."""
    pix = td.get(("agents", "observation", "pixels")).detach().cpu().numpy()  # [N, 3, H, W]
    return np.concatenate(list(pix.transpose(0, 2, 3, 1)), axis=1)


def run_episode(
    env, policy, seed: int, record: bool = False, max_steps: int | None = None, frames: list | None = None
) -> dict:
    """Play one episode after env.set_seed(seed); per-agent sums over the steps each agent was running.

    record: also return the route and AUV tracks ("example"); frames: a list the camera tiles go to.
    """
    env.set_seed(int(seed))
    _reset_policy(policy)
    td = env.reset()
    n = td.get(("agents", "alive")).shape[-2]
    stats = {
        "success": np.zeros(n, bool),
        "collision": np.zeros(n, bool),
        "lost": np.zeros(n, bool),
        "timeout": np.zeros(n, bool),
        "steps": np.zeros(n, int),
        "abs_vertical": np.zeros(n),
        "abs_lateral": np.zeros(n),
        "in_view": np.zeros(n),
    }
    route = _route_of(env) if record else None
    tracks = (
        [[p] for p in _np(td, ("agents", "observation", "position")).reshape(n, 3).tolist()]
        if record
        else None
    )
    if frames is not None:
        frames.append(_tile(td))
    limit = max_steps if max_steps is not None else 10_000
    with torch.no_grad():
        for _ in range(limit):
            td = policy(td)
            td = env.step(td)
            nxt = td.get("next")
            alive = _np(td, ("agents", "alive")).astype(bool)
            info = ("agents", "info")
            stats["steps"] += alive
            stats["abs_vertical"] += np.where(alive, np.abs(_np(nxt, (*info, "vertical_error"))), 0.0)
            stats["abs_lateral"] += np.where(alive, np.abs(_np(nxt, (*info, "lateral_error"))), 0.0)
            stats["in_view"] += np.where(alive, _np(nxt, (*info, "pipe_in_view")).astype(float), 0.0)
            for flag in ("success", "collision", "lost"):
                stats[flag] |= alive & _np(nxt, (*info, flag)).astype(bool)
            stats["timeout"] |= alive & _np(nxt, ("agents", "truncated")).astype(bool)
            if record:
                pos = _np(nxt, ("agents", "observation", "position")).reshape(n, 3)
                for i in range(n):
                    tracks[i].append(pos[i].round(3).tolist())
            if frames is not None:
                frames.append(_tile(nxt))
            if bool(nxt.get("done").any()):
                break
            td = step_mdp(td)
    if record:
        stats["example"] = {"route": route, "agents": tracks}
    return stats


def summarize(episodes: list[dict]) -> list[dict]:
    """Per-agent metrics over played episodes (see docs/BASELINES.md for the definitions)."""
    n_ep = len(episodes)
    n = len(episodes[0]["success"])
    out = []
    for i in range(n):
        succ = int(sum(bool(e["success"][i]) for e in episodes))
        steps = sum(int(e["steps"][i]) for e in episodes)
        lo, hi = wilson_interval(succ, n_ep)
        sums = {k: float(sum(e[k][i] for e in episodes)) for k in ("abs_vertical", "abs_lateral", "in_view")}
        per_step = {k: (v / steps if steps else 0.0) for k, v in sums.items()}
        out.append(
            {
                "success_rate": succ / n_ep,
                "ci95": [round(lo, 4), round(hi, 4)],
                "collisions": int(sum(bool(e["collision"][i]) for e in episodes)),
                "mean_vertical_error": round(per_step["abs_vertical"], 4),
                "mean_lateral_error": round(per_step["abs_lateral"], 4),
                "pipe_in_view": round(per_step["in_view"], 4),
                "mean_steps": round(steps / n_ep, 2),
            }
        )
    return out


def end_reasons(episodes: list[dict]) -> list[dict]:
    """Per agent, how many episodes ended in success, collision, lost track and time-out; "running" counts
    episodes cut off by run_episode's max_steps before the agent was done (0 in auv-eval)."""
    n_ep, n = len(episodes), len(episodes[0]["success"])
    out = []
    for i in range(n):
        row = {k: int(sum(bool(e.get(k, np.zeros(n, bool))[i]) for e in episodes)) for k in END_REASONS}
        row["running"] = n_ep - sum(row.values())
        out.append(row)
    return out


def evaluate_policy(
    env,
    policy,
    episodes: int,
    seed: int,
    record_example: bool = True,
    progress=None,
    frames: list | None = None,
) -> dict:
    """Play `episodes` episodes (episode k after env.set_seed(seed + k)) and return the eval dict.

    The dict holds "episodes", "seed", "per_agent", "mean_success_rate", "end_reasons" (per agent: episodes
    ended by success / collision / lost / timeout) and, with record_example, "episode_example" (episode 0's
    route and AUV tracks). auv-eval adds "policy" and "intensity".
    `frames`, if a list, receives episode 0's camera images (one [H, N*W, 3] tile per step).
    """
    if int(episodes) < 1:
        raise ConfigError(f"eval.episodes must be >= 1, got {episodes}")
    played = []
    for k in range(int(episodes)):
        played.append(
            run_episode(
                env, policy, seed + k, record=record_example and k == 0, frames=frames if k == 0 else None
            )
        )
        if progress is not None:
            progress(k + 1)
    per_agent = summarize(played)
    result = {
        "episodes": int(episodes),
        "seed": int(seed),
        "per_agent": per_agent,
        "mean_success_rate": round(float(np.mean([a["success_rate"] for a in per_agent])), 4),
        "end_reasons": end_reasons(played),
    }
    if record_example:
        result["episode_example"] = played[0]["example"]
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
