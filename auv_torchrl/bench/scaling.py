"""auv-bench's scaling section: collection frames/s with the local collectors (1 and 2 worker processes) and
with torchrl's RayCollector (1 and 2 Ray actors) in one run, and the learner's SAC update time at batch 64 and 256
on the CPU and, where CUDA is present, the GPU (docs/SCALING.md).

The Ray half starts a private local Ray instance (ray.address=null): on a machine whose network must stay
closed, run the benchmark inside a network namespace that holds only loopback (docs/SCALING.md)."""

from __future__ import annotations

import os
import statistics
import time

import torch

from auv_torchrl.bench.reference import fake_batch
from auv_torchrl.bench.training import HP, collector_frames_per_s


def _update_ms(device: str, batch: int, size: int, reps: int) -> float:
    """Median ms of one stacked SAC update of the three agents on `device` (the batch already there)."""
    from auv_torchrl.agents.sac import NetSpec, SACAgents

    agents = SACAgents(NetSpec(image_size=size), **HP, device=device)
    td = fake_batch(batch, size=size, done_at=tuple(range(9, batch, 40))).to(device)
    agents.update(td)  # warm-up
    times = []
    for _ in range(reps):
        if device.startswith("cuda"):
            torch.cuda.synchronize()
        t0 = time.perf_counter()
        agents.update(td)
        if device.startswith("cuda"):
            torch.cuda.synchronize()
        times.append((time.perf_counter() - t0) * 1000.0)
    return round(statistics.median(times), 2)


def bench_scaling(
    frames: int = 600, size: int = 32, workers=(1, 2), batches=(64, 256), reps: int = 5, ray: bool = True
) -> dict:
    """frames/s for backend local and ray at each worker count, and SAC update ms per device and batch."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    out: dict = {"camera": size, "camera_backend": "raycast", "torch_threads": torch.get_num_threads()}
    for device in ["cpu"] + (["cuda"] if torch.cuda.is_available() else []):  # first: no worker running
        for b in batches:
            out[f"update_{device}_batch{b}_ms"] = _update_ms(device, b, size, reps)
    if not torch.cuda.is_available():
        out["cuda"] = "not available"
    for backend in ("local", "ray") if ray else ("local",):
        for w in workers:
            try:
                out[f"{backend}_{w}_frames_per_s"] = collector_frames_per_s(
                    frames, size, w, "env.camera.backend=raycast", f"collector.backend={backend}"
                )
            except Exception as exc:  # one backend failing must not hide the others' figures
                out[f"{backend}_{w}_frames_per_s"] = f"error: {type(exc).__name__}: {exc}"
    return out
