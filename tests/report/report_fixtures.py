"""Fixed eval JSON laid out like a Table 1 sweep: Hydra job dirs, learning-curve points, baselines."""

from __future__ import annotations

import json
from pathlib import Path

import yaml

# successes out of 150 per (intensity, seed): AUV1, AUV2, AUV3
SAC = {
    (0.25, 0): (150, 149, 148),
    (0.25, 1): (149, 149, 150),
    (0.5, 0): (146, 141, 143),
    (0.5, 1): (144, 140, 145),
    (0.75, 0): (137, 132, 134),
    (0.75, 1): (135, 130, 131),
}
LOS = {0.25: (120, 118, 119), 0.5: (100, 99, 98), 0.75: (80, 81, 79), 1.0: (60, 58, 61)}
RANDOM = {0.25: (0, 0, 1), 0.5: (0, 0, 0), 0.75: (0, 0, 0), 1.0: (0, 0, 0)}


def eval_json(policy, intensity, successes, episodes=150, seed=None, example=False, frames=None):
    rates = [k / episodes for k in successes]
    d = {
        "policy": policy,
        "intensity": intensity,
        "episodes": episodes,
        "route_seeds": "held-out",
        "per_agent": [
            {
                "success_rate": r,
                "ci95": [0.0, 1.0],
                "collisions": 0,
                "mean_vertical_error": 0.1,
                "mean_lateral_error": 0.2,
                "pipe_in_view": 0.9,
                "mean_steps": 100.0,
            }
            for r in rates
        ],
        "mean_success_rate": sum(successes) / (episodes * len(successes)),
    }
    if seed is not None:
        d["seed"] = seed
    if frames is not None:
        d["frames"] = frames
    if example:
        xs = [float(x) for x in range(0, 101, 10)]
        d["episode_example"] = {
            "route": [[x, 0.1 * x, 0.0] for x in xs],
            "agents": [[[x, 0.1 * x + off, 2.0 + 0.01 * x] for x in xs] for off in (-3.0, 0.0, 3.0)],
        }
    return d


def write(path: Path, obj) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(obj) if not isinstance(obj, str) else obj)
    return path


def train_cfg(intensity, seed, intensity_range=None, backend="csv"):
    return {
        "seed": seed,
        "current": {"kind": "roms", "intensity": intensity, "intensity_range": intensity_range},
        "collector": {"total_frames": 1000},
        "logger": {"backend": backend, "project": "auv-torchrl", "group": None, "mode": "offline"},
    }


def make_sweep(root: Path, sac=SAC, baselines=True, curves=True, backend="csv") -> Path:
    for (inten, seed), ks in sac.items():
        job = root / f"i{inten}_s{seed}"
        write(job / ".hydra" / "config.yaml", yaml.safe_dump(train_cfg(inten, seed, backend=backend)))
        write(job / "eval.json", eval_json("checkpoint", inten, ks, seed=seed, example=(seed == 0)))
        (job / "policy.pt").write_bytes(b"")
        if curves:
            for j, frames in enumerate((200, 400, 600)):
                part = tuple(max(0, k * (j + 1) // 3 // 5) for k in ks)
                write(
                    job / "eval" / f"step_{frames}.json",
                    eval_json("checkpoint", inten, part, episodes=30, seed=seed, frames=frames),
                )
    if baselines:
        for name, table in (("los", LOS), ("random", RANDOM)):
            for inten, ks in table.items():
                write(
                    root / "baselines" / f"{name}_{inten}" / "eval.json", eval_json(name, inten, ks, seed=0)
                )
    return root
