"""The env in worker processes: ParallelEnv, Collector and MultiSyncCollector (spawn, module-level factory)."""

import pickle

import pytest
import torch
from torchrl.collectors import Collector, MultiSyncCollector
from torchrl.envs import ParallelEnv, SerialEnv

from auv_torchrl.envs import EnvFactory

OVR = ["env.camera.size=8", "current=uniform", "current.intensity=0.5", "env.max_steps=12"]


def test_factory_pickles_and_builds():
    f = pickle.loads(pickle.dumps(EnvFactory(OVR, seed=3)))
    env = f()
    assert env.reset()["agents", "observation", "pixels"].shape == (3, 3, 8, 8)
    env.close()


@pytest.mark.slow
def test_parallel_env_matches_serial():
    par = ParallelEnv(2, [EnvFactory(OVR, seed=1), EnvFactory(OVR, seed=2)], mp_start_method="spawn")
    ser = SerialEnv(2, [EnvFactory(OVR, seed=1), EnvFactory(OVR, seed=2)])
    try:
        torch.manual_seed(0)
        a = par.rollout(15, break_when_any_done=False)
        torch.manual_seed(0)
        b = ser.rollout(15, break_when_any_done=False)
    finally:
        par.close()
        ser.close()
    assert a.batch_size == (2, 15)
    assert torch.equal(
        a["next", "agents", "observation", "position"], b["next", "agents", "observation", "position"]
    )
    assert torch.equal(
        a["next", "agents", "observation", "pixels"], b["next", "agents", "observation", "pixels"]
    )
    assert a["next", "done"].any()  # episodes ended (max_steps 12) and were reset inside the rollout


def test_collector_in_process():
    col = Collector(EnvFactory(OVR, seed=0), policy=None, frames_per_batch=20, total_frames=40)
    batches = [b for b in col]
    col.shutdown()
    assert len(batches) == 2 and batches[0]["agents", "observation", "pixels"].shape[-4:] == (3, 3, 8, 8)
    assert batches[0]["next", "done"].any()


@pytest.mark.slow
def test_multisync_collector_workers():
    col = MultiSyncCollector(
        [EnvFactory(OVR, seed=0), EnvFactory(OVR, seed=100)],
        policy=None,
        frames_per_batch=24,
        total_frames=48,
    )
    try:
        batches = [b.clone() for b in col]
    finally:
        col.shutdown()
    assert len(batches) == 2
    b = batches[0]
    assert b["next", "agents", "reward"].shape[-2:] == (3, 1)
    assert b.numel() == 24 and b["next", "done"].any()
