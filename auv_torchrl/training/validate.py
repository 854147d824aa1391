"""Settings that each type-check but cannot work together: rejected before any worker starts."""

from __future__ import annotations

import importlib.util
import re

import torch
from omegaconf import DictConfig

from auv_torchrl.errors import ConfigError
from auv_torchrl.training.logging import require_backend

LOGGERS = ("csv", "wandb", "tensorboard")
BACKENDS = ("local", "ray")
DEVICE = re.compile(r"cpu|cuda(:\d+)?")


def resolve_device(key: str, name: str, allow_auto: bool = True) -> tuple[torch.device, str]:
    """The torch device that setting `key`=`name` asks for (auto: cuda when torch.cuda.is_available(), else
    cpu) and how it was chosen ("auto: ..." or "KEY=NAME"); ConfigError naming the setting for an unknown
    string or a GPU this machine lacks."""
    if allow_auto and name == "auto":
        if torch.cuda.is_available():
            return torch.device("cuda"), "auto: CUDA available"
        return torch.device("cpu"), "auto: no CUDA available"
    choices = "auto | cpu | cuda | cuda:N" if allow_auto else "cpu | cuda | cuda:N"
    if not isinstance(name, str) or DEVICE.fullmatch(name) is None:
        raise ConfigError(f"{key} must be {choices}, got {name!r}")
    device = torch.device(name)
    if device.type == "cuda":
        if not torch.cuda.is_available():
            instead = f"{key}=cpu" + (" or auto" if allow_auto else "")
            raise ConfigError(f"{key}={name}: CUDA is not available on this machine (use {instead})")
        if device.index is not None and device.index >= torch.cuda.device_count():
            raise ConfigError(f"{key}={name}: this machine has {torch.cuda.device_count()} CUDA device(s)")
    return device, f"{key}={name}"


def check_devices(cfg: DictConfig) -> None:
    """ConfigError where `device` or `collector.policy_device` names no device of this machine."""
    resolve_device("device", cfg.device)
    resolve_device("collector.policy_device", cfg.collector.policy_device, allow_auto=False)


def check_config(cfg: DictConfig, devices: bool = True) -> None:
    """Raise ConfigError naming the first incompatible setting (`devices`: the devices too, which a job sent
    to another machine is checked for there)."""
    if devices:
        check_devices(cfg)
    c, a, b, e, k = cfg.collector, cfg.algo, cfg.buffer, cfg.eval, cfg.checkpoint
    checks = [
        (c.num_workers >= 1, f"collector.num_workers must be >= 1, got {c.num_workers}"),
        (c.frames_per_batch >= 1, f"collector.frames_per_batch must be >= 1, got {c.frames_per_batch}"),
        (
            c.num_workers <= 1 or c.frames_per_batch % c.num_workers == 0,
            f"collector.frames_per_batch={c.frames_per_batch} must be a multiple of "
            f"collector.num_workers={c.num_workers}",
        ),
        (
            c.total_frames >= c.frames_per_batch,
            f"collector.total_frames={c.total_frames} is smaller than collector.frames_per_batch={c.frames_per_batch}",
        ),
        (
            (c.start_frames == 0) == (c.start_intensity is None),
            "collector.start_intensity and collector.start_frames go together (a start stage needs both), got "
            f"start_intensity={c.start_intensity} start_frames={c.start_frames}",
        ),
        (
            0.0 <= c.flip_current_v <= 1.0,
            f"collector.flip_current_v must be a probability in [0, 1], got {c.flip_current_v}",
        ),
        (
            c.start_intensity is None or c.start_intensity >= 0,
            f"collector.start_intensity must be >= 0 (m/s), got {c.start_intensity}",
        ),
        (
            0 <= c.start_frames < c.total_frames and c.start_frames % c.frames_per_batch == 0,
            f"collector.start_frames={c.start_frames} must be a multiple of collector.frames_per_batch="
            f"{c.frames_per_batch} in [0, collector.total_frames={c.total_frames})",
        ),
        (a.batch_size >= 1, f"algo.batch_size must be >= 1, got {a.batch_size}"),
        (a.batch_size <= b.size, f"algo.batch_size={a.batch_size} is larger than buffer.size={b.size}"),
        (
            b.size > c.frames_per_batch,
            f"buffer.size={b.size} must exceed collector.frames_per_batch="
            f"{c.frames_per_batch} (one batch must fit with its episode tails)",
        ),
        (a.lr > 0, f"algo.lr must be > 0, got {a.lr}"),
        (0 <= a.gamma <= 1, f"algo.gamma must be in [0, 1], got {a.gamma}"),
        (0 < a.tau <= 1, f"algo.tau must be in (0, 1], got {a.tau}"),
        (a.alpha_init > 0, f"algo.alpha_init must be > 0, got {a.alpha_init}"),
        (a.min_alpha > 0, f"algo.min_alpha must be > 0, got {a.min_alpha}"),
        (a.updates_per_batch >= 1, f"algo.updates_per_batch must be >= 1, got {a.updates_per_batch}"),
        (
            a.actor_ema is None or 0 <= a.actor_ema < 1,
            f"algo.actor_ema must be in [0, 1) or null, got {a.actor_ema}",
        ),
        (e.episodes >= 1, f"eval.episodes must be >= 1, got {e.episodes}"),
        (e.every_frames >= 0, f"eval.every_frames must be >= 0 (0 = no evaluation), got {e.every_frames}"),
        (
            e.get("intensity") is None or e.intensity >= 0,
            f"eval.intensity must be >= 0 (m/s) or null (the run's current), got {e.get('intensity')}",
        ),
        (k.every_frames >= 1, f"checkpoint.every_frames must be >= 1, got {k.every_frames}"),
        (
            k.every_frames % c.frames_per_batch == 0,
            f"checkpoint.every_frames={k.every_frames} must be a multiple of collector.frames_per_batch="
            f"{c.frames_per_batch} (checkpoints are written between batches)",
        ),
        (k.keep >= 1, f"checkpoint.keep must be >= 1, got {k.keep}"),
        (
            cfg.logger.backend in LOGGERS,
            f"logger.backend must be one of {LOGGERS}, got {cfg.logger.backend!r}",
        ),
        (
            cfg.logger.mode in ("offline", "online", "disabled"),
            f"logger.mode must be offline | online | disabled, got {cfg.logger.mode!r}",
        ),
    ]
    for ok, msg in checks:
        if not ok:
            raise ConfigError(msg)
    require_backend(cfg.logger.backend)
    check_ray(cfg)


def check_ray(cfg: DictConfig) -> None:
    """collector.backend and, with backend=ray, the ray group, ray itself and the camera."""
    c = cfg.collector
    if c.backend not in BACKENDS:
        raise ConfigError(f"collector.backend must be one of {BACKENDS}, got {c.backend!r}")
    if c.envs_per_worker < 1:
        raise ConfigError(f"collector.envs_per_worker must be >= 1, got {c.envs_per_worker}")
    if c.backend == "local":
        if c.envs_per_worker != 1:
            raise ConfigError(
                "collector.envs_per_worker applies to collector.backend=ray (local: one env a worker)"
            )
        return
    if importlib.util.find_spec("ray") is None:
        raise ConfigError('collector.backend=ray needs ray: pip install "auv-torchrl[ray]"')
    if cfg.env.camera.backend != "raycast":
        raise ConfigError(
            "collector.backend=ray needs env.camera.backend=raycast: the OpenGL camera's EGL context cannot be "
            f"made current in a Ray actor's thread (got env.camera.backend={cfg.env.camera.backend})"
        )
    per_collector = c.frames_per_batch // c.num_workers if c.sync else c.frames_per_batch
    if per_collector % c.envs_per_worker:
        raise ConfigError(
            f"collector.frames_per_batch={c.frames_per_batch} must split evenly over collector.num_workers="
            f"{c.num_workers} collectors of collector.envs_per_worker={c.envs_per_worker} envs"
        )
    if cfg.ray.num_cpus_per_worker <= 0:
        raise ConfigError(f"ray.num_cpus_per_worker must be > 0, got {cfg.ray.num_cpus_per_worker}")
