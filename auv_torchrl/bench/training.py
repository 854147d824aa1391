"""Training benchmark sections of auv-bench: SAC update time (stacked vs per-agent loop), collector frames/s
(1 and 2 workers), replay bytes per transition (compact vs naive). Each comparison is measured side by side."""

from __future__ import annotations

import os
import statistics
import time
from functools import partial

import torch

from auv_torchrl.agents.sac import NetSpec, SACAgents
from auv_torchrl.bench.reference import LoopSACAgents, fake_batch
from auv_torchrl.training.replay import CompactReplay, naive_bytes_per_transition

HP = dict(lr=3e-4, gamma=0.98, tau=0.01, alpha_init=0.2, target_entropy=None)


def _fake_replay_batch(batch: int, size: int, n_agents: int = 3):
    td = fake_batch(batch, n_agents=n_agents, size=size, done_at=tuple(range(9, batch, 40)))
    return td


def _time(fn, reps: int) -> float:
    fn()  # warm-up
    t0 = time.perf_counter()
    for _ in range(reps):
        fn()
    return (time.perf_counter() - t0) / reps * 1000.0


def bench_sac_update(batches=(4, 64, 256), sizes=(32, 64), reps: int = 3, rounds: int = 5) -> dict:
    """ms per SAC update of all 3 agents: one stacked update (grouped convolutions, as trained, and the torchrl
    modules' vmapped forward) vs a Python loop of 3 per-agent updates. The three alternate, `reps` updates each,
    over `rounds` rounds; medians, and the median of each round's loop / stacked ratio (a shared host's speed
    drifts within seconds, so a ratio within a round is the steadier figure).

    Per camera size, `scaling` splits each update's time into a fixed cost and a cost per sample, from the smallest
    and the largest batch: vectorising removes per-call work (the fixed cost), while the work per sample, the same
    convolutions, is what the loop pays too; `per_sample_loop_over_stacked` is the ratio a large batch tends to."""
    from auv_torchrl.agents.networks import StackedAgentNet
    from auv_torchrl.training.memory import retain_freed_memory

    retained = retain_freed_memory()  # as auv-train's learner does (process-wide, so every update below)

    def stacked_agents(spec, grouped: bool) -> SACAgents:
        agents = SACAgents(spec, **HP)
        for m in agents.modules():
            if isinstance(m, StackedAgentNet):
                m.grouped = grouped  # the actor's and the critics' (the loss reads it per call)
        return agents

    out = {
        "agents": 3,
        "torch_threads": torch.get_num_threads(),
        "rounds": rounds,
        "retain_freed_memory": retained,
    }
    by_batch: dict[int, dict[int, dict[str, float]]] = {}
    for size, batch in ((s, b) for s in sizes for b in batches):
        spec = NetSpec(image_size=size)
        td = _fake_replay_batch(batch, size)
        runs = {
            "stacked_ms": stacked_agents(spec, True).update,
            "stacked_vmap_ms": stacked_agents(spec, False).update,
            "loop_ms": LoopSACAgents(spec, **HP).update,
        }
        times = {k: [] for k in runs}
        for _ in range(rounds):
            for k, update in runs.items():
                times[k].append(_time(partial(update, td), reps))
        ratios = [lp / st for lp, st in zip(times["loop_ms"], times["stacked_ms"], strict=True)]
        medians = {k: statistics.median(v) for k, v in times.items()}
        out[f"{size}x{size}_batch{batch}"] = {k: round(v, 1) for k, v in medians.items()} | {
            "loop_over_stacked": round(statistics.median(ratios), 2)
        }
        by_batch.setdefault(size, {})[batch] = medians
    if len(batches) > 1:
        for size, rows in by_batch.items():
            out[f"{size}x{size}_scaling"] = update_scaling(rows)
    return out


def update_scaling(rows: dict[int, dict[str, float]]) -> dict:
    """{batch: {"stacked_ms", "loop_ms", ...}} -> the fixed ms and ms per sample of the stacked and loop updates,
    a line through the smallest and the largest batch."""
    lo, hi = min(rows), max(rows)
    out = {"batches": [lo, hi]}
    for k in ("stacked", "loop"):
        per = (rows[hi][f"{k}_ms"] - rows[lo][f"{k}_ms"]) / (hi - lo)
        out[f"{k}_fixed_ms"] = round(rows[lo][f"{k}_ms"] - lo * per, 2)
        out[f"{k}_per_sample_ms"] = round(per, 4)
    st = out["stacked_per_sample_ms"]
    out["per_sample_loop_over_stacked"] = round(out["loop_per_sample_ms"] / st, 2) if st > 0 else None
    return out


def collector_frames_per_s(frames: int, size: int, workers: int, *overrides: str) -> float:
    """Frames/s of the training's own collector (training.builders.make_collector) with the training actor,
    after two warm-up batches; `overrides` pick e.g. the camera or the collector backend."""
    from omegaconf import OmegaConf

    from auv_torchrl.config import compose
    from auv_torchrl.training.builders import make_agents, make_collector, shutdown_collector

    cfg = compose(
        [
            f"env.camera.size={size}",
            f"collector.num_workers={workers}",
            "collector.frames_per_batch=100",
            f"collector.total_frames={frames + 200}",
            "algo.init_random_frames=0",
            *overrides,
        ]
    )
    agents = make_agents(cfg)
    coll = make_collector(cfg, agents.actor, OmegaConf.to_container(cfg, resolve=True), 0)
    try:
        it = iter(coll)
        next(it)
        next(it)  # warm-up: workers started, first episodes running
        t0, n = time.perf_counter(), 0
        while n < frames:
            n += next(it).numel()
        return round(n / (time.perf_counter() - t0), 1)
    finally:
        shutdown_collector(coll)


def bench_collector(frames: int = 600, size: int = 32, workers=(1, 2)) -> dict:
    """Collection frames/s (env steps of all AUVs) with the training actor, 1 worker vs 2 workers."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    out = {"camera": size}
    for w in workers:
        out[f"workers_{w}_frames_per_s"] = collector_frames_per_s(frames, size, w)
    if len(workers) == 2:
        a, b = (out[f"workers_{w}_frames_per_s"] for w in workers)
        out["speedup_2_over_1"] = round(b / a, 2)
    return out


def bench_replay_bytes(size: int = 64, frames: int = 400) -> dict:
    """Bytes per stored transition: compact (each image once) vs naive (obs and next obs images)."""
    import tempfile

    batch = fake_batch(frames, size=size, done_at=tuple(range(99, frames, 100)))
    with tempfile.TemporaryDirectory() as d:
        compact = CompactReplay(4 * frames, 256, f"{d}/c")
        compact.extend(batch)
        naive_b = naive_bytes_per_transition(batch)
        comp_b = compact.bytes_per_transition()
    return {
        "camera": size,
        "naive_bytes": round(naive_b),
        "compact_bytes": round(comp_b),
        "compact_over_naive": round(comp_b / naive_b, 3),
        "episode_len": 100,
    }
