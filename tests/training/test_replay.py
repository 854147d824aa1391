"""Compact replay stores each image once and samples back exactly the transitions it was given."""

import pytest
import torch

from auv_torchrl.bench.reference import fake_batch
from auv_torchrl.training.replay import KEEP, NEXT_PIX, CompactReplay, naive_bytes_per_transition


@pytest.fixture(scope="module")
def env_batch():
    """Two worker streams [2, T] of a real env with short episodes (several resets inside each stream)."""
    from auv_torchrl.envs import make_env

    streams = []
    for seed in (0, 1):
        env = make_env(["env.camera.size=16", "env.max_steps=12"], seed=seed)
        streams.append(env.rollout(45, break_when_any_done=False))
        env.close()
    return torch.stack(streams, 0)


def _check_exact(replay, originals):
    """Every sampled transition equals, key by key, the original row it came from."""
    valid = replay.storage._storage.get("valid")[: len(replay.storage)].reshape(-1)
    slot_to_row = torch.full(valid.shape, -1, dtype=torch.long)
    slot_to_row[valid] = torch.arange(int(valid.sum()))
    sample = replay.sample(400)
    rows = slot_to_row[sample.get("index")]
    assert (rows >= 0).all()
    ref = originals[rows]
    for key in [*KEEP, NEXT_PIX]:
        assert torch.equal(sample.get(key).to(ref.get(key).dtype), ref.get(key)), key
    return sample


def test_sampling_returns_exactly_what_was_stored(env_batch, tmp_path):
    assert bool(env_batch.get(("next", "done")).any()), "the streams should hold episode ends"
    replay = CompactReplay(1000, 64, tmp_path)
    replay.extend(env_batch)
    sample = _check_exact(replay, env_batch.reshape(-1))
    assert sample.get(NEXT_PIX).dtype == torch.uint8


def test_one_worker_batches_and_wrap_around(tmp_path):
    """Successive [T] batches of one worker; capacity smaller than the data (round-robin overwrite)."""
    batches = [fake_batch(40, done_at=(7, 20), seed=s) for s in range(4)]
    replay = CompactReplay(97, 32, tmp_path)
    for b in batches:
        replay.extend(b)
    # the slots hold the newest transitions; rebuild the same order from the writes' tail
    valid = replay.storage._storage.get("valid").reshape(-1)
    assert len(replay.storage) == 97
    cursor = replay.rb._writer._cursor % 97
    order = torch.cat([torch.arange(cursor, 97), torch.arange(0, cursor)])
    n_valid_kept = int(valid[order].sum())
    originals = torch.cat(batches)[-n_valid_kept:]
    # slot -> row in chronological order of the surviving slots
    slot_to_row = torch.full((97,), -1, dtype=torch.long)
    ranks = torch.cumsum(valid[order].long(), 0) - 1
    slot_to_row[order[valid[order]]] = ranks[valid[order]]
    sample = replay.sample(300)
    rows = slot_to_row[sample.get("index")]
    assert (rows >= 0).all()
    ref = originals[rows]
    for key in [*KEEP, NEXT_PIX]:
        assert torch.equal(sample.get(key), ref.get(key)), key


def test_bytes_per_transition_at_most_60_percent_of_naive(tmp_path):
    batch = fake_batch(200, size=64, done_at=(50, 120, 199))
    compact = CompactReplay(1000, 32, tmp_path / "c")
    compact.extend(torch.stack([batch, batch.clone()], 0))
    naive = CompactReplay(1000, 32, tmp_path / "n", compact=False)
    naive.extend(batch)
    ratio = compact.bytes_per_transition() / naive_bytes_per_transition(batch)
    assert naive.bytes_per_transition() == pytest.approx(naive_bytes_per_transition(batch), rel=1e-3)
    assert ratio <= 0.6, ratio


def test_dump_and_load_round_trip(env_batch, tmp_path):
    replay = CompactReplay(500, 32, tmp_path / "a")
    replay.extend(env_batch)
    replay.dump(tmp_path / "dump")
    other = CompactReplay(500, 32, tmp_path / "b")
    other.load(tmp_path / "dump")
    assert len(other) == len(replay)
    _check_exact(other, env_batch.reshape(-1))
