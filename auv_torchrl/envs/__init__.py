"""TorchRL side: the two ways to build the env.

- `make_env(cfg_or_overrides, seed=..., device=...)` builds an AUVPipelineEnv here and now;
- `EnvFactory(cfg_or_overrides, seed=..., ...)` is its picklable zero-argument form for worker processes
  (collector workers, the torchrl Evaluator, ParallelEnv; spawn-safe).

Either takes a composed config (DictConfig or dict with "env" and "current" entries, e.g. a training run's
config) or a list of Hydra overrides of conf/config.yaml.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

from auv_torchrl.envs.pipeline_env import INFO_KEYS, AUVPipelineEnv


def unwrap_env(env):
    """The innermost env under TransformedEnv wrappers (batched envs are returned as they are)."""
    from torchrl.envs import TransformedEnv

    while isinstance(env, TransformedEnv):
        env = env.base_env
    return env


def _env_config(cfg_or_overrides: Any, config_name: str = "config"):
    """The DictConfig with "env" and "current" that `cfg_or_overrides` gives (composed if overrides)."""
    from omegaconf import DictConfig, OmegaConf

    from auv_torchrl.errors import ConfigError

    if isinstance(cfg_or_overrides, str):
        raise ConfigError(f"make_env takes a list of overrides, not one string: [{cfg_or_overrides!r}]")
    if isinstance(cfg_or_overrides, DictConfig):
        cfg = cfg_or_overrides
    elif isinstance(cfg_or_overrides, Mapping):
        cfg = OmegaConf.create(dict(cfg_or_overrides))
    else:
        from auv_torchrl.config import compose

        cfg = compose(list(cfg_or_overrides), config_name=config_name)
    if "env" not in cfg or "current" not in cfg:
        raise ConfigError("the config must have 'env' and 'current' entries (compose conf/config.yaml)")
    return cfg


def make_env(
    cfg_or_overrides: Any = (), *, seed: int | None = None, device="cpu", config_name: str = "config"
) -> AUVPipelineEnv:
    """Build the env from a composed config or from Hydra overrides of conf/<config_name>.yaml (e.g.
    ["current.intensity=0.5", "env.camera.size=32"]). `seed` defaults to the config's seed (or 0). The config
    is checked first (ConfigError naming the setting)."""
    cfg = _env_config(cfg_or_overrides, config_name)
    if seed is None:
        seed = int(cfg.get("seed", 0) or 0)
    return AUVPipelineEnv(cfg.env, cfg.current, seed=seed, device=device)


class EnvFactory:
    """`make_env` as a picklable zero-argument constructor for worker processes (spawn-safe).

    The config is composed (if overrides) and resolved here, in the parent; the factory holds its env, current
    and seed as plain containers. Calling it in the worker sets MUJOCO_GL / PYOPENGL_PLATFORM to egl unless
    set, torch's intra-op threads to `threads` if given, and builds the env."""

    def __init__(
        self,
        cfg_or_overrides: Any = (),
        *,
        seed: int | None = None,
        device="cpu",
        threads: int | None = None,
        config_name: str = "config",
    ):
        from omegaconf import OmegaConf

        cfg = _env_config(cfg_or_overrides, config_name)
        self.cfg = {k: OmegaConf.to_container(cfg[k], resolve=True) for k in ("env", "current")}
        if "seed" in cfg:
            self.cfg["seed"] = cfg.seed
        self.seed, self.device, self.threads = seed, device, threads

    def __call__(self) -> AUVPipelineEnv:
        os.environ.setdefault("MUJOCO_GL", "egl")
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
        if self.threads is not None:
            import torch

            torch.set_num_threads(int(self.threads))
        return make_env(self.cfg, seed=self.seed, device=self.device)


__all__ = ["AUVPipelineEnv", "EnvFactory", "INFO_KEYS", "make_env", "unwrap_env"]
