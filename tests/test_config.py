"""The Hydra schemas name typos and wrong types at composition, before anything runs."""

import dataclasses
import typing
from pathlib import Path

import pytest
from hydra.errors import ConfigCompositionException
from omegaconf import MISSING, OmegaConf

from auv_torchrl.config import AlgoConfig, EvaluateConfig, TrainConfig, compose


def test_defaults_compose_with_issue_keys():
    cfg = compose()
    for key in [
        "seed",
        "collector.total_frames",
        "collector.frames_per_batch",
        "collector.num_workers",
        "buffer.size",
        "algo.batch_size",
        "algo.lr",
        "algo.target_entropy",
        "eval.every_frames",
        "eval.episodes",
        "checkpoint.every_frames",
        "env.camera.size",
        "current.intensity",
    ]:
        node = cfg
        for part in key.split("."):
            assert part in node, key
            node = node[part]
    assert cfg.logger.backend == "csv"


def test_paper_preset_has_letter_values():
    cfg = compose(["algo=vhm_sac_paper"])
    assert (cfg.algo.lr, cfg.algo.batch_size, cfg.algo.alpha_init, cfg.algo.target_entropy) == (
        5e-4,
        256,
        1.0,
        -6.0,
    )


@pytest.mark.parametrize("logger", ["csv", "wandb", "tensorboard"])
def test_logger_choices(logger):
    assert compose([f"logger={logger}"]).logger.backend == logger


@pytest.mark.parametrize(
    "override",
    ["env.camera.sise=3", "algo.lrr=1", "env.camera.size=abc", "collector.num_workers=two", "logger=mlflow"],
)
def test_typos_and_wrong_types_are_named(override):
    with pytest.raises(ConfigCompositionException) as err:
        compose([override])
    assert override.split("=")[0].split(".")[-1] in str(err.value) or "logger" in str(err.value)


CONF = Path(__file__).resolve().parents[1] / "conf"


def _groups(config_name):
    """The config groups in the defaults list of conf/<config_name>.yaml."""
    defaults = OmegaConf.to_container(OmegaConf.load(CONF / f"{config_name}.yaml").defaults)
    return {k for d in defaults if isinstance(d, dict) for k in d}


# each app config alone, and with every option of each of its groups (algo=vhm_sac_paper, current=tidal, ...)
COMPOSED = [
    (name, overrides)
    for name in ("config", "evaluate")
    for overrides in [[]]
    + [[f"{g}={f.stem}"] for g in sorted(_groups(name)) for f in sorted((CONF / g).glob("*.yaml"))]
]


def _schemas(cls, seen=None):
    """The dataclass `cls` and every dataclass its fields are typed with, recursively."""
    seen = {} if seen is None else seen
    seen[cls.__name__] = cls
    for hint in typing.get_type_hints(cls).values():
        if dataclasses.is_dataclass(hint) and hint.__name__ not in seen:
            _schemas(hint, seen)
    return seen


def test_every_schema_field_is_missing():
    """The schemas name and type the keys; every value comes from conf/ (no default in the dataclasses)."""
    schemas = _schemas(TrainConfig) | _schemas(EvaluateConfig)
    nested = {"EnvConfig", "CameraConfig", "AUVConfig", "CurrentConfig", "AlgoConfig", "EvalConfig"}
    assert nested <= set(schemas)
    with_default = [
        f"{cls.__name__}.{f.name}"
        for cls in schemas.values()
        for f in dataclasses.fields(cls)
        if f.default is not MISSING or f.default_factory is not dataclasses.MISSING
    ]
    assert with_default == []


@pytest.mark.parametrize("config_name,overrides", COMPOSED)
def test_composed_configs_have_every_value(config_name, overrides):
    assert OmegaConf.missing_keys(compose(overrides, config_name=config_name)) == set()


@pytest.mark.parametrize("preset", ["discrete_sac", "vhm_sac_paper"])
def test_algo_presets_state_every_key(preset):
    stated = set(OmegaConf.load(CONF / "algo" / f"{preset}.yaml")) - {"defaults"}
    assert stated == {f.name for f in dataclasses.fields(AlgoConfig)}
