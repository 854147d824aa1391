"""The Hydra schemas name typos and wrong types at composition, before anything runs."""

import pytest
from hydra.errors import ConfigCompositionException

from auv_torchrl.config import compose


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
