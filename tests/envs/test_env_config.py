"""Invalid configs fail with one ConfigError naming the setting, before any simulation starts."""

import pytest

from auv_torchrl.envs import make_env
from auv_torchrl.errors import ConfigError


@pytest.mark.parametrize(
    "override,word",
    [
        (["env.n_agents=0"], "n_agents"),
        (["env.offsets=[0.0,0.1,3.0]"], "overlap"),
        (["env.n_agents=2"], "offsets"),
        (["env.camera.size=0"], "camera.size"),
        (["current.intensity=-0.5"], "intensity"),
        (["env.reward=dense"], "env.reward"),
        (["env.camera.backend=vulkan"], "backend"),
        (["env.camera.water=clear"], "camera.water"),
        (["env.camera.fog_end=2.0"], "fog_end"),
        (["env.camera.attenuation=[0.1,0.2]"], "attenuation"),
        (["env.camera.backscatter=[0.1,-0.2,0.1]"], "backscatter"),
        (["env.thresholds.min_vertical=3.0"], "min_vertical"),
        (["env.physics_dt=0.03"], "physics_dt"),
    ],
)
def test_bad_config_is_named(override, word, monkeypatch):
    import auv_torchrl.sim.task as task

    def boom(*a, **k):
        raise AssertionError("simulation started before the config was checked")

    monkeypatch.setattr(task.PipelineTask, "__init__", boom)
    with pytest.raises(ConfigError, match=word.replace(".", r"\.")):
        make_env(override)


def test_env_config_needs_every_key():
    """as_env_config takes a complete env config (what compose gives); a missing key is named, not defaulted."""
    from omegaconf import OmegaConf

    from auv_torchrl.config import compose
    from auv_torchrl.sim.config import EnvConfig, as_env_config

    env = OmegaConf.to_container(compose().env)
    assert as_env_config(env) == OmegaConf.to_object(compose().env)
    assert isinstance(as_env_config(env), EnvConfig)
    del env["camera"]["water"], env["max_steps"]
    with pytest.raises(ConfigError, match=r"env\.camera\.water, env\.max_steps"):
        as_env_config(env)
    with pytest.raises(ConfigError, match="sise"):
        as_env_config({**env, "camera": {"sise": 3}})
