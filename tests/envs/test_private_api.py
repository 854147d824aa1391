"""The private tensordict / torchrl API the env relies on (docs/ARCHITECTURE.md) behaves as it is used."""

import torch
from tensordict import TensorDict

from auv_torchrl.envs import make_env
from auv_torchrl.envs.step_mdp import FastStepMDP


def test_new_unsafe_keeps_the_given_entries_and_the_attributes_step_mdp_reads():
    a, b = torch.zeros(3, 2), torch.ones(3, 1, dtype=torch.bool)
    inner = TensorDict({"b": b}, batch_size=[3])
    td = TensorDict._new_unsafe(
        {"a": a, "inner": inner}, batch_size=torch.Size([3]), device=None, nested=False
    )
    assert type(td) is TensorDict and td.batch_size == (3,) and td.device is None
    assert td.get("a") is a and td.get("inner") is inner  # the very objects: no copy, no conversion
    assert td._tensordict == {"a": a, "inner": inner}
    assert td._batch_size == td.batch_size and td._device == td.device
    assert td._td_dim_names is None
    assert TensorDict({"a": a}, batch_size=[3], names=["agent"])._td_dim_names is not None


def test_step_mdp_is_cached_like_envbase_caches_its_own():
    env = make_env(["env.camera.size=8", "current=none", "env.max_steps=5"])
    try:
        first = env._step_mdp
        assert isinstance(first, FastStepMDP) and env._step_mdp is first
    finally:
        env.close()
