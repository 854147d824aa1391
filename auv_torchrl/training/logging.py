"""Loggers through torchrl (csv | wandb | tensorboard). wandb runs offline by default; its WANDB_MODE is set
for this job only and restored at the end, so one multirun job's mode never leaks into the next."""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path

from omegaconf import DictConfig
from torchrl.record.loggers import get_logger

from auv_torchrl.errors import ConfigError

_UNSET = object()
EXTRAS = {"wandb": "wandb", "tensorboard": "tensorboard"}  # logger.backend -> the module its extra installs


def require_backend(backend: str) -> None:
    """ConfigError naming the extra to install when logger.backend's package is missing (csv needs none)."""
    module = EXTRAS.get(backend)
    if module is not None and importlib.util.find_spec(module) is None:
        raise ConfigError(
            f"logger={backend} needs the {module} package, which the core install leaves out: "
            f'pip install "auv-torchrl[{backend}]" (or logger=csv)'
        )


def _sweep_group() -> str | None:
    try:
        from hydra.core.hydra_config import HydraConfig
        from hydra.types import RunMode

        hc = HydraConfig.get()
        if hc.mode == RunMode.MULTIRUN:
            return Path(hc.sweep.dir).name
    except Exception:
        return None
    return None


def make_logger(
    cfg: DictConfig, run_dir: Path, cfg_container: dict, state: dict | None = None, tags: tuple[str, ...] = ()
):
    """(logger, saved WANDB_MODE) for this job; `state` is a checkpointed logger state (resume); `tags` label
    the wandb run (a sweep job's intensity, seed and recipe stage)."""
    lc = cfg.logger
    require_backend(lc.backend)
    saved = os.environ.get("WANDB_MODE", _UNSET)
    kwargs = {}
    if lc.backend == "wandb":
        os.environ["WANDB_MODE"] = lc.mode
        kwargs["wandb_kwargs"] = dict(
            project=lc.project,
            group=lc.group or _sweep_group(),
            config=cfg_container,
            offline=lc.mode == "offline",
            tags=list(tags) or None,
        )
    name = f"{cfg.algo.name}_seed{cfg.seed}"
    logger = get_logger(
        lc.backend, logger_name=str(run_dir / "logs"), experiment_name=name, state_dict=state, **kwargs
    )
    if lc.backend != "wandb":
        logger.log_hparams(cfg_container) if lc.backend == "csv" else None
    return logger, saved


def restore_wandb_mode(saved) -> None:
    if saved is _UNSET:
        os.environ.pop("WANDB_MODE", None)
    else:
        os.environ["WANDB_MODE"] = saved


def log_eval_table(logger, res: dict) -> None:
    """wandb only: the per-AUV eval metrics of one round as a table (other backends get the scalars)."""
    from torchrl.record.loggers.wandb import WandbLogger

    if not isinstance(logger, WandbLogger):
        return
    import wandb

    cols = [
        "auv",
        "success_rate",
        "ci95_lo",
        "ci95_hi",
        "collisions",
        "mean_vertical_error",
        "mean_lateral_error",
        "pipe_in_view",
        "mean_steps",
    ]
    rows = [
        [
            i + 1,
            a["success_rate"],
            a["ci95"][0],
            a["ci95"][1],
            a["collisions"],
            a["mean_vertical_error"],
            a["mean_lateral_error"],
            a["pipe_in_view"],
            a["mean_steps"],
        ]
        for i, a in enumerate(res["per_agent"])
    ]
    logger.experiment.log(
        {"eval/per_auv": wandb.Table(columns=cols, data=rows), "eval/frames": res["frames"]}
    )


def log_eval_video(logger, res: dict) -> None:
    """wandb only: episode 0 of the round through the AUVs' cameras (the GIF beside step_<frames>.json).

    Logged from the file, so no video encoder (moviepy) is needed.
    """
    from torchrl.record.loggers.wandb import WandbLogger

    if not isinstance(logger, WandbLogger) or not res.get("video"):
        return
    import wandb

    logger.experiment.log(
        {"eval/video": wandb.Video(res["video"], format="gif"), "eval/frames": res["frames"]}
    )
