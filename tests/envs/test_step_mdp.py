"""FastStepMDP gives what torchrl's _StepMDP gives, on the env's own data and with extra entries."""

import pytest
import torch
from tensordict import LazyStackedTensorDict, NonTensorData, TensorDict
from torchrl.envs.utils import _StepMDP

from auv_torchrl.envs import make_env
from auv_torchrl.envs.step_mdp import FastStepMDP, _Fallback


@pytest.fixture(scope="module")
def env():
    e = make_env(["env.camera.size=8", "current=uniform", "current.intensity=0.5", "env.max_steps=6"], seed=1)
    yield e
    e.close()


def _nodes(td, prefix=()):
    """{key: value} over every entry, nested TensorDicts included."""
    out = {}
    for key, value in td.items():
        out[prefix + (key,)] = value
        if isinstance(value, TensorDict):
            out.update(_nodes(value, prefix + (key,)))
    return out


def _assert_same(fast, ref, given):
    assert type(fast) is type(ref)
    a, b = _nodes(fast), _nodes(ref)
    assert list(a) == list(b)  # the same keys in the same order
    assert fast.batch_size == ref.batch_size and fast.device == ref.device
    given_ids = {id(v) for v in _nodes(given).values() if isinstance(v, TensorDict)} | {id(given)}
    for key, x in a.items():
        y = b[key]
        if isinstance(y, TensorDict):
            assert type(x) is TensorDict and x.batch_size == y.batch_size and x.device == y.device, key
            assert id(x) not in given_ids, key  # a new TensorDict, as _StepMDP makes
        else:
            assert x is y, key  # the very same tensor


def _step(env, td):
    td.set(("agents", "action"), env.action_spec.rand()["agents", "action"])
    return env.step(td)


def test_env_uses_it_and_matches_torchrl_over_episodes(env):
    assert isinstance(env._step_mdp, FastStepMDP)
    ref = _StepMDP(env, exclude_action=False)
    td = env.reset()
    for _ in range(14):  # two episodes and a bit: steps, the last ones, and the resets after them
        out = _step(env, td)
        nxt = env._step_mdp(out)
        _assert_same(nxt, ref(out), out)
        td = env.maybe_reset(nxt)


def test_extra_entries_are_carried_like_torchrl(env):
    ref = _StepMDP(env, exclude_action=False)
    out = _step(env, env.reset())
    out.set(("agents", "logits"), torch.randn(3, 6))  # a policy output
    out.set(("agents", "observation", "features"), torch.randn(3, 4))  # a transform's observation
    out.set(("collector", "traj_ids"), torch.zeros((), dtype=torch.int64))  # a collector's bookkeeping
    out.set("_reset", torch.ones(1, dtype=torch.bool))  # excluded, as torchrl does
    out.set(("next", "extra"), torch.ones(2))  # not an observation: dropped
    _assert_same(env._step_mdp(out), ref(out), out)
    assert "_reset" not in env._step_mdp(out).keys()


@pytest.mark.parametrize("kind", ["non-tensor", "lazy stack", "names"])
def test_other_data_go_to_torchrl(env, kind):
    ref = _StepMDP(env, exclude_action=False)
    out = _step(env, env.reset())
    if kind == "non-tensor":
        out.set("note", NonTensorData("x"))
    elif kind == "lazy stack":
        out.set(
            "stack",
            LazyStackedTensorDict.lazy_stack([TensorDict(a=torch.zeros(1)), TensorDict(a=torch.ones(1))]),
        )
    else:
        out.set(("agents", "named"), TensorDict(a=torch.zeros(3), batch_size=[3], names=["agent"]))
    fast = FastStepMDP(env, exclude_action=False)
    with pytest.raises(_Fallback):
        fast._fast(out)
    got, want = fast(out), ref(out)
    assert set(got.keys(True, True)) == set(want.keys(True, True))
    for key in want.keys(True, True, is_leaf=lambda c: not isinstance(c, TensorDict)):
        assert type(got.get(key)) is type(want.get(key)), key
