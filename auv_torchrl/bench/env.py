"""Env speed, measured side by side on one env instance: raw composer steps/s vs AUVPipelineEnv steps/s.

`python -m auv_torchrl.bench.env [--steps N] [override ...]` or `auv-bench --only env`.
Both loops run the same action sequence (mostly "front", some random moves), reset when the episode ends,
on one thread, in alternating blocks (each block replays the same seeded episode in both loops, so they
simulate and render exactly the same states) so that machine load hits both alike. The wrapper's overhead is given
three ways: from the two rates, as the median over blocks, and in-loop (TorchRL loop time outside the
composer env's step/reset over the time inside it; the least sensitive to other load on the machine).
`--clock cpu` times the loops by this process's CPU time instead of the wall clock (less moved by other
processes on the machine). It first draws `--warm-episodes` episodes (default 150) so that one-time costs (a ROMS field's snapshot samples,
shader compilation) stay out of the steady state it times.
"""

from __future__ import annotations

import os
import sys
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")


def bench_env(
    steps: int = 1000,
    overrides=("current=uniform", "current.intensity=0.5", "env.camera.size=64"),
    rounds: int = 20,
    seed: int = 0,
    warm_episodes: int = 150,
    clock: str = "wall",
) -> dict:
    import numpy as np
    import torch

    from auv_torchrl.envs import make_env

    if clock not in ("wall", "cpu"):
        raise ValueError(f"clock must be 'wall' or 'cpu', got {clock!r}")
    now = time.perf_counter if clock == "wall" else time.process_time  # cpu: this process's CPU time
    torch.set_num_threads(1)
    env = make_env(list(overrides), seed=seed)
    n = env.n_agents
    rng = np.random.default_rng(seed)
    acts = np.where(rng.random((steps, n)) < 0.7, 4, rng.integers(0, 6, size=(steps, n)))
    onehot = torch.nn.functional.one_hot(torch.from_numpy(acts), 6).to(torch.int64)
    raw = env.composer_env
    per = max(steps // rounds, 1)
    t_raw = t_rl = 0.0
    n_raw = n_rl = 0
    ratios = []
    # time spent inside the composer env during the TorchRL loop: the wrapper's share, measured in-loop
    inner = [0.0]
    raw_step, raw_reset = raw.step, raw.reset

    def timed(fn):
        def call(*a):
            t = now()
            out = fn(*a)
            inner[0] += now() - t
            return out

        return call

    # warm-up: a ROMS field samples each snapshot on its node grid once per process (~30 ms each, kept for later
    # episodes), which a training worker does in its first ~100 of ~1000 episodes; the first renders compile
    # shaders. What is timed below is the steady state.
    t0 = time.perf_counter()
    for _ in range(warm_episodes):
        raw.reset()
    warm_s = time.perf_counter() - t0
    for k in range(min(20, steps)):
        raw.step(acts[k])

    def run_raw(r, block):
        raw.random_state.seed(seed + r)
        raw.reset()
        t0 = now()
        for k in block:
            ts = raw.step(acts[k])
            if ts.last():
                raw.reset()
        return now() - t0

    def run_rl(r, block):
        env.set_seed(seed + r)
        td = env.reset()
        raw.step, raw.reset = timed(raw_step), timed(raw_reset)
        t0 = now()
        for k in block:
            td.set(("agents", "action"), onehot[k])
            _, td = env.step_and_maybe_reset(td)
        dt = now() - t0
        raw.step, raw.reset = raw_step, raw_reset
        return dt

    for r in range(rounds):
        # both loops replay the same episode (seed + r) with the same actions: identical states and renders;
        # the order alternates (raw first in even rounds) so that a drift in machine speed hits both alike
        block = range(r * per, min((r + 1) * per, steps))
        if r % 2 == 0:
            dt_raw = run_raw(r, block)
            dt_rl = run_rl(r, block)
        else:
            dt_rl = run_rl(r, block)
            dt_raw = run_raw(r, block)
        t_raw += dt_raw
        n_raw += len(block)
        t_rl += dt_rl
        n_rl += len(block)
        ratios.append(dt_rl / dt_raw - 1.0)
    # where the time goes: the cameras alone
    task = env.task
    pixels = task.render_cameras(raw.physics)
    t0 = time.perf_counter()
    for _ in range(50):
        task.render_cameras(raw.physics, pixels)
    render_ms = (time.perf_counter() - t0) / 50 * 1e3
    size = int(env.env_cfg.camera.size)
    env.close()
    raw_sps = n_raw / t_raw
    rl_sps = n_rl / t_rl
    return {
        "n_agents": n,
        "clock": clock,
        "camera": f"{size}x{size} {env.env_cfg.camera.backend}",
        "substeps_per_step": int(round(env.env_cfg.control_dt / env.env_cfg.physics_dt)),
        "steps": n_rl,
        "raw_composer_steps_per_s": round(raw_sps, 1),
        "torchrl_steps_per_s": round(rl_sps, 1),
        "wrapper_overhead_pct": round(100.0 * (raw_sps / rl_sps - 1.0), 1),
        "wrapper_overhead_median_block_pct": round(100.0 * float(np.median(ratios)), 1),
        "wrapper_overhead_in_loop_pct": round(100.0 * (t_rl - inner[0]) / inner[0], 1),
        "load_average_1min": round(os.getloadavg()[0], 2),
        "cameras_ms_per_step": round(render_ms, 2),
        "warm_up_episodes": warm_episodes,
        "warm_up_s": round(warm_s, 2),
        "floor_steps_per_s": 60,
        "meets_floor": bool(rl_sps >= 60 and (t_rl - inner[0]) / inner[0] <= 0.15),
    }


# issue 6's goal: >= 1000 three-AUV env steps/s per core with cameras (the fast camera, the letter's current)
GOAL_OVERRIDES = ("current=roms", "current.intensity=0.5", "env.camera.size=32", "env.camera.backend=raycast")
GOAL_STEPS_PER_S = 1000


def bench_env_goal(steps: int = 1000, warm_episodes: int = 150) -> dict:
    """`bench_env` on the goal's configuration (32x32 ray-cast cameras, ROMS current at 0.5 m/s), with the goal."""
    result = bench_env(steps, GOAL_OVERRIDES, warm_episodes=warm_episodes)
    result["goal_steps_per_s"] = GOAL_STEPS_PER_S
    result["meets_goal"] = bool(result["torchrl_steps_per_s"] >= GOAL_STEPS_PER_S)
    return result


def main(argv=None) -> int:
    import argparse
    import json

    p = argparse.ArgumentParser(prog="python -m auv_torchrl.bench.env", description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=600)
    p.add_argument(
        "--warm-episodes", type=int, default=150, help="episodes drawn before timing (default 150)"
    )
    p.add_argument(
        "--clock", choices=("wall", "cpu"), default="wall", help="time the loops by wall clock or by CPU time"
    )
    p.add_argument(
        "overrides", nargs="*", default=["current=uniform", "current.intensity=0.5", "env.camera.size=64"]
    )
    args = p.parse_args(argv)
    result = bench_env(args.steps, args.overrides, warm_episodes=args.warm_episodes, clock=args.clock)
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
