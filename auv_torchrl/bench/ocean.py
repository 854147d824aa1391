"""Benchmark of the current query the simulator makes (3 points, one time) for each field kind.

    python -m auv_torchrl.bench.ocean       (or `auv-bench --only current`)

Each kind is measured in the same process, interleaved (uniform, roms, ... repeated), so the figures are
side by side under the same load; the median over repeats is reported, with the best one, and the
median CPU time of the thread (what a query costs when other jobs share the cores).
"""

from __future__ import annotations

import json
import os
import time

import numpy as np

from auv_torchrl.ocean.make import make_current_field

BOX = ((-29.0, 129.0), (-115.6, 115.6), (0.0, 8.5))  # the default env's operating box
DURATION = 150.0
KINDS = {
    "none": {"kind": "none"},
    "uniform": {"kind": "uniform", "intensity": 0.5, "direction_deg": 90.0},
    "roms": {"kind": "roms", "intensity": 0.5},
    "roms_turbulent": {"kind": "roms", "intensity": 0.5, "turbulence": 0.1},
}


def _time_queries(field, points, n: int) -> tuple[float, float]:
    """(wall, CPU) seconds per query over n queries at increasing times (as the simulator calls it). The
    CPU time of this thread excludes the time spent waiting for a core while other jobs run."""
    v = field.velocity
    ts = np.linspace(0.0, DURATION, n).tolist()
    start, cpu = time.perf_counter(), time.thread_time()
    for t in ts:
        v(t, points)
    return (time.perf_counter() - start) / n, (time.thread_time() - cpu) / n


def bench_current_query(n: int = 20_000, repeats: int = 7, seed: int = 0) -> dict:
    """Microseconds per 3-point velocity query for each kind, plus build (wall ms) and start_episode
    (CPU ms, the per-episode resample) costs."""
    rng = np.random.default_rng(seed)
    out: dict = {"points_per_query": 3, "queries_per_repeat": n, "repeats": repeats}
    fields, build_ms, episode_ms = {}, {}, {}
    for name, cfg in KINDS.items():
        t0 = time.perf_counter()
        fields[name] = make_current_field(cfg, BOX, DURATION)
        build_ms[name] = 1e3 * (time.perf_counter() - t0)
        for s in range(3):  # warm the snapshot cache a little, then time fresh windows (CPU time)
            fields[name].start_episode(np.random.default_rng(100 + s))
        t0 = time.thread_time()
        for s in range(5):
            fields[name].start_episode(np.random.default_rng(s))
        episode_ms[name] = 1e3 * (time.thread_time() - t0) / 5
    lo = np.array([b[0] for b in BOX])
    hi = np.array([b[1] for b in BOX])
    points = lo + (hi - lo) * rng.random((3, 3))
    wall: dict[str, list[float]] = {k: [] for k in fields}
    cpu: dict[str, list[float]] = {k: [] for k in fields}
    for f in fields.values():  # warm-up
        _time_queries(f, points, min(n, 1000))
    for _ in range(repeats):
        for name, f in fields.items():
            w, c = _time_queries(f, points, n)
            wall[name].append(1e6 * w)
            cpu[name].append(1e6 * c)
    for name in fields:
        out[f"{name}_us_per_query"] = round(float(np.median(wall[name])), 2)
        out[f"{name}_us_best"] = round(float(np.min(wall[name])), 2)
        out[f"{name}_cpu_us_per_query"] = round(float(np.median(cpu[name])), 2)
    out["build_ms"] = {k: round(v, 1) for k, v in build_ms.items()}
    out["start_episode_cpu_ms"] = {k: round(v, 1) for k, v in episode_ms.items()}
    out["target_us"] = 20.0
    out["load_avg_1min"] = round(os.getloadavg()[0], 2)  # other jobs on the cores inflate every figure
    return out


if __name__ == "__main__":
    print(json.dumps(bench_current_query(), indent=2))
