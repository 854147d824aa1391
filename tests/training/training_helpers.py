"""Tiny training configs shared by the training tests (16x16 cameras, short episodes, a few hundred frames)."""

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PY = sys.executable

TINY = [
    "env.camera.size=16",
    "env.max_steps=40",
    "collector.total_frames=400",
    "collector.frames_per_batch=100",
    "collector.num_workers=2",
    "buffer.size=1000",
    "algo.batch_size=32",
    "algo.init_random_frames=100",
    "algo.updates_per_batch=2",
    "eval.every_frames=200",
    "eval.episodes=2",
    "checkpoint.every_frames=200",
    "logger.log_every_frames=100",
]


def run_train(args, run_dir=None, timeout=240, env=None):
    """auv-train in a subprocess (real worker processes); returns CompletedProcess."""
    extra = [f"hydra.run.dir={run_dir}"] if run_dir is not None else []
    e = dict(os.environ, MUJOCO_GL="egl", PYOPENGL_PLATFORM="egl", AUV_NO_PROGRESS="1", **(env or {}))
    return subprocess.run(
        [PY, "-m", "auv_torchrl.train", *args, *extra],
        cwd=REPO,
        env=e,
        timeout=timeout,
        capture_output=True,
        text=True,
    )


def compose_tiny(extra=()):
    from auv_torchrl.config import compose

    return compose([*TINY, *extra])
