"""Helpers for the simulation tests: real composer envs with the project's config and current fields."""

import numpy as np

from auv_torchrl.config import compose
from auv_torchrl.ocean import make_current_field
from auv_torchrl.sim import episode_duration, make_composer_env, operating_box

WIDE = ["env.thresholds.max_lateral=1000", "env.thresholds.max_vertical=100", "env.max_steps=1000"]


def build(overrides=(), seed=0):
    cfg = compose(list(overrides) + ["env.camera.size=8"])
    field = make_current_field(cfg.current, box=operating_box(cfg.env), duration_s=episode_duration(cfg.env))
    return make_composer_env(cfg.env, field, seed=seed), cfg


def velocities(env):
    """World-frame linear velocity [N, 3] of each AUV's free joint."""
    task = env.task
    _, _, _, vidx, _ = task._bound
    return env.physics.data.qvel[vidx][:, :3].copy()


def hold(env, action, steps):
    ts = None
    for _ in range(steps):
        ts = env.step(np.full(env.task.n, action))
    return ts
