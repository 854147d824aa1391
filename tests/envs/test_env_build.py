"""The two env builders: `make_env` (a config or overrides) and `EnvFactory` (its picklable form)."""

import pickle
import subprocess
import sys

import pytest
import torch
from omegaconf import OmegaConf

import auv_torchrl
from auv_torchrl.config import compose
from auv_torchrl.envs import AUVPipelineEnv, EnvFactory, make_env
from auv_torchrl.errors import ConfigError

OVR = ["env.camera.size=8", "current=uniform", "current.intensity=0.5", "env.max_steps=12"]


def _first_steps(env, steps=4):
    torch.manual_seed(0)
    try:
        return env.rollout(steps, break_when_any_done=False)
    finally:
        env.close()


def test_overrides_a_composed_config_and_its_container_build_the_same_env():
    cfg = compose([*OVR, "seed=7"])
    ref = _first_steps(make_env([*OVR, "seed=7"]))  # seed: the config's
    for given in (cfg, OmegaConf.to_container(cfg, resolve=True), {"env": cfg.env, "current": cfg.current}):
        seed = None if "seed" in given else 7
        assert (_first_steps(make_env(given, seed=seed)) == ref).all()
    assert not (_first_steps(make_env(OVR, seed=8)) == ref).all()


def test_top_level_make_env_is_the_envs_one():
    assert auv_torchrl.make_env is make_env
    env = auv_torchrl.make_env(["current.intensity=0.5", "env.camera.size=8"])
    assert isinstance(env, AUVPipelineEnv) and env.field.intensity == pytest.approx(0.5, rel=0.05)
    env.close()


@pytest.mark.parametrize("bad", ["current.intensity=0.5", {"env": {}}])
def test_what_is_not_a_config_or_overrides_is_named(bad):
    with pytest.raises(ConfigError, match="overrides|'current'"):
        make_env(bad)


def test_factory_holds_plain_containers_and_builds_the_same_env():
    f = EnvFactory(compose(OVR), seed=3, threads=1)
    assert set(f.cfg) == {"env", "current", "seed"} and type(f.cfg["env"]) is dict
    assert pickle.loads(pickle.dumps(f)).cfg == EnvFactory(OVR, seed=3).cfg
    threads = torch.get_num_threads()
    try:
        torch.set_num_threads(2)
        assert (_first_steps(pickle.loads(pickle.dumps(f))()) == _first_steps(make_env(OVR, seed=3))).all()
        assert torch.get_num_threads() == 1  # the worker's set-up
    finally:
        torch.set_num_threads(threads)


def test_envs_imports_nothing_from_training():
    code = (
        "import sys\n"
        "from auv_torchrl.envs import make_env\n"
        "make_env(['env.camera.size=8', 'current=none', 'env.max_steps=5']).close()\n"
        "print(sorted(m for m in sys.modules if m.startswith('auv_torchrl.training')))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "[]"
