"""`device` and `collector.policy_device`: the learner's device is resolved, checked and recorded; the collectors'
copy of the actor gets the learner's weights through torchrl's weight sync."""

import re

import pytest
import torch
from omegaconf import OmegaConf
from tensordict import TensorDict
from training_helpers import compose_tiny, run_train

from auv_torchrl.agents.sac import ACTION_KEY, FRONT, NetSpec, SACAgents, policy_copy, sync_policy
from auv_torchrl.errors import ConfigError

HP = dict(lr=1e-3, gamma=0.9, tau=0.01, alpha_init=0.05, target_entropy=None)
ONE_WORKER = [
    "collector.num_workers=1",
    "collector.total_frames=200",
    "eval.every_frames=0",
]


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has CUDA")
def test_device_cuda_without_cuda_exits_2_before_the_run_dir(tmp_path):
    proc = run_train(["device=cuda"], tmp_path / "run", timeout=60)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert proc.stderr.strip().splitlines() == [
        "auv-train: error: device=cuda: CUDA is not available on this machine (use device=cpu or auto)"
    ]
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize(
    "override, named",
    [
        ("device=tpu", "device must be auto | cpu | cuda | cuda:N, got 'tpu'"),
        ("device=cuda:x", "device must be auto | cpu | cuda | cuda:N, got 'cuda:x'"),
        ("collector.policy_device=auto", "collector.policy_device must be cpu | cuda | cuda:N, got 'auto'"),
        pytest.param(
            "collector.policy_device=cuda:0",
            "collector.policy_device=cuda:0: CUDA is not available",
            marks=pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has CUDA"),
        ),
    ],
)
def test_unknown_or_absent_devices_are_named(override, named):
    from auv_torchrl.training.validate import check_config

    with pytest.raises(ConfigError, match=re.escape(named)):
        check_config(compose_tiny([override]))


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has CUDA")
def _front_biased(actor) -> None:
    """The learner's actor after "training": every AUV moves front (a +50 logit)."""
    weights = TensorDict.from_module(actor)
    last = max(weights["module", "0", "module", "mlp", "params"].keys(), key=int)
    with torch.no_grad():
        weights["module", "0", "module", "mlp", "params", last, "bias"][:, FRONT] += 50.0


def test_sync_policy_copies_the_learners_weights_into_the_collectors_copy():
    learner = SACAgents(NetSpec(image_size=16), **HP)
    policy = policy_copy(learner.actor, "cpu")
    ours, theirs = TensorDict.from_module(policy), TensorDict.from_module(learner.actor)
    assert (ours == theirs).all()
    _front_biased(learner.actor)
    assert not (ours == theirs).all()
    weights = sync_policy(policy, learner.actor)
    assert (TensorDict.from_module(policy) == theirs).all() and (weights == theirs).all()
    # a copy, not the learner's storage: the collectors never see a half-done update
    first = next(iter(theirs.values(True, True)))
    assert all(v.data_ptr() != first.data_ptr() for v in ours.values(True, True))


@pytest.mark.parametrize("workers", [1, pytest.param(2, marks=pytest.mark.slow)])
def test_the_collector_acts_with_the_synced_weights(workers):
    """The collector (1: Collector in this process; 2: MultiSyncCollector's worker processes with shared-memory
    weight sync) runs a copy of the actor; after sync_policy and update_policy_weights_(weights), its next batch
    moves as the learner's actor does."""
    from auv_torchrl.training.builders import make_agents, shutdown_collector, start_collector

    cfg = compose_tiny(
        ["collector.frames_per_batch=20", "algo.init_random_frames=0", f"collector.num_workers={workers}"]
    )
    learner = make_agents(cfg)
    policy = policy_copy(learner.actor, "cpu")
    coll, it, _ = start_collector(cfg, policy, OmegaConf.to_container(cfg, resolve=True), 0)
    try:
        before = next(it).get(ACTION_KEY).argmax(-1)
        _front_biased(learner.actor)
        coll.update_policy_weights_(sync_policy(policy, learner.actor))
        after = next(it).get(ACTION_KEY).argmax(-1)
    finally:
        shutdown_collector(coll)
    assert (before != FRONT).any() and (after == FRONT).all()


def test_a_run_saved_with_buffer_prefetch_and_no_policy_device_resumes():
    """buffer.prefetch is gone from the schema and collector.policy_device is new: a saved config with the one and
    without the other still passes the checks, keeps what it saved and gets the new key's default."""
    from auv_torchrl.train import with_new_keys
    from auv_torchrl.training.validate import check_config

    composed = compose_tiny()
    old = OmegaConf.to_container(composed, resolve=True)
    old["device"] = "cpu"
    old["buffer"]["prefetch"] = 0
    del old["collector"]["policy_device"]
    resumed = with_new_keys(OmegaConf.create(old), composed)
    check_config(resumed)
    assert (
        resumed.device == "cpu" and resumed.buffer.prefetch == 0 and resumed.collector.policy_device == "cpu"
    )
