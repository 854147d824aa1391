"""Hydra ConfigStore schemas: YAML under conf/ holds defaults, these dataclasses hold names and types.

Every group's YAML starts with `defaults: [base_<group>, _self_]`, so a typo or a wrong type is named at
start-up. Each package owns the schema of its groups; this module only assembles and registers them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from auv_torchrl.ocean.config import CurrentConfig
from auv_torchrl.sim.config import EnvConfig
from auv_torchrl.training.config import (
    AlgoConfig,
    BufferConfig,
    CheckpointConfig,
    CollectorConfig,
    LoggerConfig,
    ModelConfig,
)

# the repo's conf/, packaged as auv_torchrl.conf (pyproject.toml), so a wheel composes from inside itself
CONF_DIR = Path(files("auv_torchrl.conf"))


@dataclass
class EvalConfig:
    episodes: int = 150
    every_frames: int = 20_000
    output: str | None = None
    seed_offset: int = 1_000_000  # eval seeds/routes never overlap training ones
    video: bool = False


@dataclass
class TrainConfig:
    seed: int = 0
    device: str = "cpu"
    resume: str | None = None
    init_from: str | None = None  # a fresh run starts from this run's agents (warm start, curriculum)
    env: EnvConfig = MISSING
    current: CurrentConfig = MISSING
    algo: AlgoConfig = MISSING
    model: ModelConfig = MISSING
    collector: CollectorConfig = MISSING
    buffer: BufferConfig = MISSING
    eval: EvalConfig = MISSING
    logger: LoggerConfig = MISSING
    checkpoint: CheckpointConfig = MISSING


@dataclass
class EvaluateConfig:
    seed: int = 0
    policy: str = "los"  # random | los | checkpoint
    checkpoint: str | None = None
    label: str | None = None  # auv-report's row group for this result; None: from the policy and its run
    env: EnvConfig = MISSING
    current: CurrentConfig = MISSING
    eval: EvalConfig = field(default_factory=EvalConfig)
    extra: dict[str, Any] = field(default_factory=dict)


_GROUPS = {
    "env": EnvConfig,
    "current": CurrentConfig,
    "algo": AlgoConfig,
    "model": ModelConfig,
    "collector": CollectorConfig,
    "buffer": BufferConfig,
    "eval": EvalConfig,
    "logger": LoggerConfig,
    "checkpoint": CheckpointConfig,
}

_registered = False


def register_configs() -> None:
    """Register every schema once (idempotent; call before hydra.main or compose)."""
    global _registered
    if _registered:
        return
    cs = ConfigStore.instance()
    for group, node in _GROUPS.items():
        cs.store(group=group, name=f"base_{group}", node=node)
    cs.store(name="base_train", node=TrainConfig)
    cs.store(name="base_evaluate", node=EvaluateConfig)
    _registered = True


def compose(overrides: list[str] | tuple[str, ...] = (), config_name: str = "config"):
    """Compose conf/<config_name>.yaml with overrides, outside any Hydra app (tests, notebooks, workers)."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    register_configs()
    if GlobalHydra.instance().is_initialized():
        return hydra_compose(config_name=config_name, overrides=list(overrides))
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return hydra_compose(config_name=config_name, overrides=list(overrides))


def precheck_overrides(argv: list[str], config_name: str, prog: str) -> None:
    """Compose a CLI's plain overrides before Hydra runs: a typo or wrong type exits 2 with one line."""
    import sys

    if any(a.startswith("-") for a in argv):
        return  # Hydra flags (--help, --cfg, -m, ...): Hydra handles those itself
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    overrides = [a for a in argv if not a.startswith(("hydra.", "hydra/", "+hydra", "~hydra"))]
    try:
        compose(overrides, config_name=config_name)
    except (HydraException, OmegaConfBaseException, ValueError) as exc:
        cause = f" ({exc.__cause__})" if exc.__cause__ is not None else ""
        print(f"{prog}: error: {exc}{cause}", file=sys.stderr)
        sys.exit(2)
