"""TorchRL side: `make_env(overrides)` -> AUVPipelineEnv, and picklable factories for worker processes."""

from __future__ import annotations

from typing import Any

from auv_torchrl.envs.pipeline_env import INFO_KEYS, AUVPipelineEnv


def unwrap_env(env):
    """The innermost env under TransformedEnv wrappers (batched envs are returned as they are)."""
    from torchrl.envs import TransformedEnv

    while isinstance(env, TransformedEnv):
        env = env.base_env
    return env


def _to_container(cfg: Any):
    from omegaconf import DictConfig, OmegaConf

    if isinstance(cfg, DictConfig):
        return cfg
    return OmegaConf.create(cfg)


def make_env_from_cfg(cfg: Any, seed: int | None = None, device="cpu") -> AUVPipelineEnv:
    """Build the env from a composed config (DictConfig or plain dict with "env" and "current" entries).

    `seed` defaults to cfg.seed (or 0). Validates the config first (ConfigError)."""
    from auv_torchrl.errors import ConfigError

    cfg = _to_container(cfg)
    if "env" not in cfg or "current" not in cfg:
        raise ConfigError("the config must have 'env' and 'current' entries (compose conf/config.yaml)")
    if seed is None:
        seed = int(cfg.get("seed", 0) or 0)
    return AUVPipelineEnv(cfg.env, cfg.current, seed=seed, device=device)


def make_env(
    overrides=(), seed: int | None = None, device="cpu", config_name: str = "config"
) -> AUVPipelineEnv:
    """Compose conf/<config_name>.yaml with Hydra `overrides` (e.g. ["current.intensity=0.5",
    "env.camera.size=32"]) and build the TorchRL env."""
    from auv_torchrl.config import compose

    return make_env_from_cfg(compose(list(overrides), config_name=config_name), seed=seed, device=device)


class EnvFactory:
    """Picklable zero-argument env constructor for ParallelEnv / collector workers (spawn-safe).

    EnvFactory(overrides, seed) composes in the worker; EnvFactory(cfg=dict_or_dictconfig, seed=...) skips
    composition."""

    def __init__(self, overrides=(), seed: int | None = None, cfg: Any = None, device="cpu"):
        self.overrides = list(overrides)
        self.seed = seed
        self.device = device
        if cfg is not None:
            from omegaconf import DictConfig, OmegaConf

            cfg = OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else cfg
        self.cfg = cfg

    def __call__(self) -> AUVPipelineEnv:
        if self.cfg is not None:
            return make_env_from_cfg(self.cfg, seed=self.seed, device=self.device)
        return make_env(self.overrides, seed=self.seed, device=self.device)


__all__ = ["AUVPipelineEnv", "EnvFactory", "INFO_KEYS", "make_env", "make_env_from_cfg", "unwrap_env"]
