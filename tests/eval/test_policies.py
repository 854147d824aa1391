"""Baseline policies on the real env: valid actions, LOS beats random, state resets, runs in workers."""

import functools

import pytest
import torch

from auv_torchrl import make_env
from auv_torchrl.agents.baselines import LOSPolicy, make_los_policy, make_policy
from auv_torchrl.errors import ConfigError
from auv_torchrl.evaluation import evaluate_policy

TINY = ["env.camera.size=16", "env.pipeline.length=30", "env.max_steps=60", "current.intensity=0.25"]


@pytest.fixture(scope="module")
def env():
    e = make_env(TINY)
    yield e
    e.close()


def test_random_actions_are_valid_one_hot_and_seeded(env):
    spec = env.full_action_spec[("agents", "action")]
    seen = []
    for seed in (0, 0, 1):
        policy = make_policy("random", env, seed=seed)
        env.set_seed(5)
        td = env.reset()
        acts = []
        for _ in range(8):
            td = policy(td)
            a = td.get(("agents", "action"))
            assert spec.is_in(a) and a.shape == spec.shape
            assert (a.long().sum(-1) == 1).all()
            acts.append(a.long().argmax(-1))
            td = env.step(td).get("next")
            if td.get("done").all():
                break
        seen.append(torch.cat(acts))
    assert torch.equal(seen[0], seen[1]) and not torch.equal(seen[0], seen[2])
    assert len(torch.unique(torch.cat(seen))) >= 4


def test_unknown_policy_is_named():
    with pytest.raises(ConfigError, match="'pid'"):
        make_policy("pid")


def test_los_beats_random_at_low_current(env):
    los = evaluate_policy(env, make_policy("los", env), 3, seed=1_000_000, record_example=False)
    rnd = evaluate_policy(env, make_policy("random", env, seed=0), 3, seed=1_000_000, record_example=False)
    assert los["mean_success_rate"] >= 2 / 3
    assert los["mean_success_rate"] > rnd["mean_success_rate"]
    for a_los, a_rnd in zip(los["per_agent"], rnd["per_agent"], strict=True):
        assert a_los["mean_lateral_error"] < a_rnd["mean_lateral_error"]


def _actions(env, policy, seed, steps=25):
    env.set_seed(seed)
    td = env.reset()
    out = []
    for _ in range(steps):
        td = policy(td)
        out.append(td.get(("agents", "action")).long().argmax(-1))
        td = env.step(td).get("next")
        if td.get("done").all():
            break
    return torch.stack(out)


def test_los_state_resets_on_a_new_episode_without_reset_call(env):
    fresh = _actions(env, LOSPolicy(), seed=7)
    used = LOSPolicy()
    _actions(env, used, seed=8, steps=20)  # leaves integrator and residual state behind
    assert used._state is not None and abs(used._state["residual"]).sum() > 0
    again = _actions(env, used, seed=7)  # no reset(): the position jump starts a new episode
    assert torch.equal(fresh, again)


@pytest.mark.slow
def test_los_runs_in_collector_worker_processes():
    from torchrl.collectors import MultiSyncCollector

    factory = functools.partial(make_env, TINY)
    collector = MultiSyncCollector(
        [factory], policy_factory=make_los_policy, frames_per_batch=60, total_frames=120
    )
    try:
        batches = list(collector)
    finally:
        collector.shutdown()
    data = torch.cat([b.reshape(-1) for b in batches])
    success = data.get(("next", "agents", "info", "success")).bool()
    assert data.get(("agents", "action")).long().sum(-1).eq(1).all()
    assert success.any(), "LOS in a worker process never reached its target"


def test_evaluation_is_reproducible_and_seed_dependent(env):
    a = evaluate_policy(env, make_policy("los", env), 1, seed=42)
    b = evaluate_policy(env, make_policy("los", env), 1, seed=42)
    c = evaluate_policy(env, make_policy("los", env), 1, seed=43)
    assert a == b
    assert a["episode_example"]["route"] != c["episode_example"]["route"]


def test_baselines_in_a_batched_env():
    from torchrl.envs import SerialEnv

    env = SerialEnv(2, functools.partial(make_env, TINY))
    try:
        for name in ("los", "random"):
            ro = env.rollout(45, make_policy(name, env, seed=0), break_when_any_done=False)
            act = ro.get(("agents", "action"))
            assert act.shape == (2, 45, 3, 6) and act.sum(-1).eq(1).all()
            if name == "los":  # 30 m routes: every AUV of both envs reaches its target within 45 steps
                assert ro.get(("next", "agents", "info", "success")).any(1).all()
    finally:
        env.close()
