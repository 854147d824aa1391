"""auv-bench: the project's speed figures, each comparison measured side by side in one run.

Sections come from the packages that own them (ocean, envs, sim camera, training). Prints a table and, with
--json FILE, writes every figure with the machine it was measured on. docs/PERFORMANCE.md keeps the latest.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import platform
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

# section name -> (module, function, keyword arguments for --quick)
SECTIONS = {
    "current": ("auv_torchrl.bench.ocean", "bench_current_query", {}),
    "env": ("auv_torchrl.bench.env", "bench_env", {"steps": 100, "warm_episodes": 20}),
    "env_goal": ("auv_torchrl.bench.env", "bench_env_goal", {"steps": 200, "warm_episodes": 20}),
    "camera": ("auv_torchrl.bench.camera", "bench_camera", {}),
    "sac_update": ("auv_torchrl.bench.training", "bench_sac_update", {}),
    "collector": ("auv_torchrl.bench.training", "bench_collector", {}),
    "replay": ("auv_torchrl.bench.training", "bench_replay_bytes", {}),
    "scaling": ("auv_torchrl.bench.scaling", "bench_scaling", {"frames": 300, "reps": 2}),
}
# run only when named (--only): scaling starts a Ray instance (docs/SCALING.md)
ON_REQUEST = ("scaling",)


def machine() -> dict:
    import torch

    info = {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "torch": torch.__version__,
        "torch_threads": torch.get_num_threads(),
    }
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    info["cpu_model"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return info


def run_section(name: str, quick: bool) -> dict:
    module, func, quick_kwargs = SECTIONS[name]
    try:
        fn = getattr(importlib.import_module(module), func)
    except (ImportError, AttributeError) as exc:
        return {"error": f"not available: {exc}"}
    import torch

    threads = torch.get_num_threads()  # a section's own setting (env: one core) must not leak into the next
    start = time.perf_counter()
    try:
        result = fn(**(quick_kwargs if quick else {}))
    except Exception as exc:  # a failing section must not hide the others' figures
        return {"error": f"{type(exc).__name__}: {exc}"}
    finally:
        torch.set_num_threads(threads)
    result = dict(result)
    result["section_wall_s"] = round(time.perf_counter() - start, 2)
    return result


def _flatten(prefix: str, value, out: list):
    if isinstance(value, dict):
        for k, v in value.items():
            _flatten(f"{prefix}.{k}" if prefix else str(k), v, out)
    else:
        out.append((prefix, value))


def format_table(results: dict) -> str:
    rows: list[tuple[str, object]] = []
    for name, res in results.items():
        _flatten(name, res, rows)
    width = max(len(k) for k, _ in rows) if rows else 10
    lines = [f"{'figure':<{width}}  value", f"{'-' * width}  -----"]
    for k, v in rows:
        v = f"{v:.4g}" if isinstance(v, float) else v
        lines.append(f"{k:<{width}}  {v}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="auv-bench", description=__doc__.splitlines()[0])
    p.add_argument("--only", nargs="+", choices=sorted(SECTIONS), help="run only these sections")
    p.add_argument("--quick", action="store_true", help="fewer repetitions (noisier figures)")
    p.add_argument("--json", type=Path, help="write all figures and the machine to this JSON file")
    args = p.parse_args(argv)
    results = {"machine": machine()}
    for name in args.only or [n for n in SECTIONS if n not in ON_REQUEST]:
        print(f"[auv-bench] {name} ...", file=sys.stderr, flush=True)
        results[name] = run_section(name, args.quick)
    print(format_table(results))
    if args.json:
        tmp = args.json.with_suffix(args.json.suffix + ".tmp")
        tmp.write_text(json.dumps(results, indent=2, default=str))
        tmp.replace(args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
