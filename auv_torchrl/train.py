"""auv-train: three AUVs, one discrete-SAC agent each, assembled by Hydra over conf/ (see docs/TRAINING.md).

auv-train                                  # defaults (make train)
auv-train algo=vhm_sac_paper logger=wandb  # the letter's literal values, wandb offline
auv-train resume=RUN_DIR                   # continue a run from its last checkpoint
auv-train init_from=RUN_DIR current.intensity=1.0   # a new run starting from that run's agents
auv-train -m experiment=table1 current.intensity=0.25,0.5,0.75,1.0 seed=0   # Table 1 (make sweep)

Each job runs as its recipe says (conf/recipe/, auv_torchrl/training/recipe.py).
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import hydra
from omegaconf import DictConfig

from auv_torchrl.config import CONF_DIR, register_configs
from auv_torchrl.errors import AUVTorchRLError

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

register_configs()


# keys the schema gained with a default that trains differently from the runs saved before them: such a run,
# resumed, goes on with the value it ran with (a key given on the command line is in `saved` already)
RAN_WITHOUT = {"collector.flip_current_v": 0.0}


def with_new_keys(saved: DictConfig, composed: DictConfig, prefix: str = "") -> DictConfig:
    """A resumed run's config (read untyped from its checkpoint, the command line's overrides merged in by
    torchrl's resume_config) with the keys added to the schema since it was saved, at their composed values
    (RAN_WITHOUT's at the value the run ran with); every saved key, one since removed included, is kept as saved."""
    for key, value in composed.items():
        dotted = f"{prefix}{key}"
        if key not in saved:
            saved[key] = RAN_WITHOUT.get(dotted, value)
        elif isinstance(value, DictConfig) and isinstance(saved[key], DictConfig):
            with_new_keys(saved[key], value, f"{dotted}.")
    return saved


def run(cfg: DictConfig, run_dir: str) -> dict:
    from torchrl.checkpoint import resume_config

    from auv_torchrl.errors import CheckpointError
    from auv_torchrl.training.checkpoints import resolve_resume
    from auv_torchrl.training.experiment import train
    from auv_torchrl.training.recipe import check_recipe, run_job
    from auv_torchrl.training.validate import check_config

    if cfg.resume:
        try:
            ckpt = resolve_resume(cfg.resume)
        except CheckpointError as exc:
            raise CheckpointError(f"resume: {exc}") from None
        overrides = [o for o in _task_overrides() if not o.startswith("resume=")]
        resumed = with_new_keys(resume_config(cfg, ckpt, overrides=overrides), cfg)
        resumed.resume = cfg.resume
        check_config(resumed)
        return train(resumed, cfg.resume, resume_path=ckpt)
    check_recipe(cfg)
    return run_job(cfg, run_dir)


def _task_overrides() -> list[str]:
    from hydra.core.hydra_config import HydraConfig

    try:
        return list(HydraConfig.get().overrides.task)
    except ValueError:
        return []


def train_task(cfg: DictConfig) -> dict:
    """One job (Hydra's task function; module-level, so that launchers can pickle it by name)."""
    from hydra.core.hydra_config import HydraConfig

    from auv_torchrl.training.preempt import Preempted

    try:
        summary = run(cfg, HydraConfig.get().runtime.output_dir)
    except Preempted as exc:
        print(f"auv-train: {exc}", file=sys.stderr, flush=True)
        exc.chain()  # under submitit: its requeue
        sys.exit(exc.exit_code)
    except AUVTorchRLError as exc:
        print(f"auv-train: error: {exc}", file=sys.stderr, flush=True)
        sys.exit(2)
    print(f"auv-train: {_summary_line(summary)}", flush=True)
    return summary


def _table1_line(path: str) -> str:
    res = json.loads(Path(path).read_text())
    rates = ", ".join(f"AUV{i + 1} {a['success_rate']:.2%}" for i, a in enumerate(res["per_agent"]))
    return (f"{res['mean_success_rate']:.2%} success ({rates}) over {res['episodes']} Table 1 episodes at "
            f"{res['intensity']} m/s: {path}")  # fmt: skip


def _summary_line(summary: dict) -> str:
    final = summary.get("final_eval")
    where = f"run dir {summary['run_dir']}"
    if "table1" in summary:
        return "; ".join(_table1_line(path) for path in summary["table1"])
    if final is not None:
        rates = ", ".join(f"AUV{i + 1} {a['success_rate']:.2f}" for i, a in enumerate(final["per_agent"]))
        return (f"{summary['frames']} frames; final success {final['mean_success_rate']:.2f} ({rates}) over "
                f"{final['episodes']} held-out episodes; {where}")  # fmt: skip
    return f"{summary.get('frames', 'no new')} frames; {where}"


_app = hydra.main(config_path=str(CONF_DIR), config_name="config", version_base="1.3")(train_task)


# launchers whose jobs run on other machines: their devices are checked there, at the job's start
REMOTE_LAUNCHERS = ("slurm", "submitit_slurm", "ray", "ray_aws")


def _precheck(argv: list[str]) -> None:
    """Overrides that do not compose, or settings that cannot work together (a device this machine lacks, a
    logger whose package is missing, a recipe that contradicts itself, ...): exit 2 with one line, before Hydra
    makes a run dir; with -m, every job of the sweep. A resume is checked on its saved config in `run`; here
    only its devices."""
    from auv_torchrl.config import precheck_overrides
    from auv_torchrl.training.recipe import check_recipe
    from auv_torchrl.training.validate import check_devices

    remote = any(a.startswith("hydra/launcher=") and a.split("=", 1)[1] in REMOTE_LAUNCHERS for a in argv)
    for cfg in precheck_overrides(argv, "config", "auv-train"):
        try:
            if cfg.resume:
                remote or check_devices(cfg)
            else:
                check_recipe(cfg, devices=not remote)
        except AUVTorchRLError as exc:
            print(f"auv-train: error: {exc}", file=sys.stderr, flush=True)
            sys.exit(2)


def main() -> None:
    _precheck(sys.argv[1:])
    _app()


if __name__ == "__main__":
    main()
