"""Compact replay: each camera image is stored once.

A collected stream of transitions (one row per env step, per collector worker) is cut into segments at episode
ends. A segment of L transitions takes L + 1 slots of a `TensorDictReplayBuffer(LazyMemmapStorage)`: slot j holds
the observation pixels of transition j and the slot after the segment's last transition holds that
transition's next pixels (marked invalid, never sampled). The next pixels of a sampled slot i are the pixels of
slot i + 1 (mod capacity). The writer is round-robin, so the slot before the write cursor is always the tail of
the newest segment and overwriting never separates a valid slot from its successor.

Pixels stay uint8 in storage and in the sampled batch; the networks cast them to float / 255. The storage is a
CPU memmap whatever the learner's device; a batch sampled for a CUDA learner goes there through pinned memory.
"""

from __future__ import annotations

from pathlib import Path

import torch
from tensordict import TensorDictBase
from torchrl.data import LazyMemmapStorage, TensorDictReplayBuffer
from torchrl.data.replay_buffers.samplers import RandomSampler

PIX = ("agents", "observation", "pixels")
NEXT_PIX = ("next", *PIX)
VEC = ("current", "position", "pose")
KEEP = [
    PIX,
    *[("agents", "observation", k) for k in VEC],
    ("agents", "action"),
    ("agents", "alive"),
    *[("next", "agents", "observation", k) for k in VEC],
    *[("next", "agents", k) for k in ("reward", "done", "terminated", "truncated")],
]


class ValidSampler(RandomSampler):
    """Uniform over the slots that hold a transition (tails of segments excluded)."""

    def sample(self, storage, batch_size: int):
        n = len(storage)
        valid = storage._storage.get("valid")[:n].reshape(-1)
        idx = torch.nonzero(torch.as_tensor(valid), as_tuple=False).squeeze(-1)
        if idx.numel() == 0:
            raise RuntimeError("the replay buffer holds no transition yet")
        return idx[torch.randint(idx.numel(), (batch_size,))], {}


def as_streams(batch: TensorDictBase) -> TensorDictBase:
    """Collector output -> [W, T] (one row per worker); a single worker's [T] becomes [1, T]."""
    return batch.unsqueeze(0) if batch.ndim == 1 else batch.reshape(-1, batch.shape[-1])


def compact_segments(batch: TensorDictBase) -> TensorDictBase:
    """Collector batch -> flat slots (transitions + one tail slot per segment), with a 'valid' flag."""
    pieces = []
    for stream in as_streams(batch).unbind(0):
        t_len = stream.shape[0]
        done = stream.get(("next", "done")).reshape(t_len)
        ends = torch.nonzero(done).squeeze(-1).tolist()
        if not ends or ends[-1] != t_len - 1:
            ends.append(t_len - 1)
        start = 0
        for end in ends:
            seg = stream[start : end + 1]
            rows = seg.select(*KEEP).clone()
            rows.set("valid", torch.ones(rows.shape[0], dtype=torch.bool))
            tail = rows[-1:].clone()
            tail.set(PIX, seg[-1:].get(NEXT_PIX))
            tail.set("valid", torch.zeros(1, dtype=torch.bool))
            pieces += [rows, tail]
            start = end + 1
    return torch.cat(pieces, 0)


class CompactReplay:
    """Replay of transitions without duplicated images; `sample()` returns obs and next obs pixels."""

    def __init__(
        self,
        size: int,
        batch_size: int,
        scratch_dir: str | Path | None = None,
        compact: bool = True,
        device: torch.device | str = "cpu",
    ):
        self.compact = compact
        self.device = torch.device(device)
        self.storage = LazyMemmapStorage(size, scratch_dir=None if scratch_dir is None else str(scratch_dir))
        self.batch_size = batch_size
        kw = {"sampler": ValidSampler()} if compact else {}
        self.rb = TensorDictReplayBuffer(storage=self.storage, **kw)

    def __len__(self) -> int:
        return len(self.rb)

    def extend(self, batch: TensorDictBase) -> None:
        """Add a collector batch ([T] or [W, T])."""
        if self.compact:
            self.rb.extend(compact_segments(batch))
        else:
            flat = batch.reshape(-1).select(*KEEP, NEXT_PIX)
            self.rb.extend(flat)

    def sample(self, batch_size: int | None = None) -> TensorDictBase:
        data = self.rb.sample(batch_size or self.batch_size)
        if self.compact:
            succ = (data.get("index").reshape(-1) + 1) % self.storage.max_size
            data.set(NEXT_PIX, torch.as_tensor(self.storage._storage.get(PIX)[succ]).clone())
        if self.device.type == "cuda":
            data = data.pin_memory().to(self.device, non_blocking=True)
        return data

    def bytes_per_transition(self) -> float:
        """Bytes of storage per stored transition (tail slots included)."""
        td = self.storage._storage
        n_slots = len(self.storage)
        if n_slots == 0:
            return float("nan")
        row = sum(v[0].numel() * v.element_size() for v in td.values(True, True))
        n_trans = int(td.get("valid")[:n_slots].sum()) if self.compact else n_slots
        return row * n_slots / max(n_trans, 1)

    # torchrl.checkpoint DumpLoad adapter
    def dump(self, path) -> None:
        self.rb.dumps(path)

    def load(self, path) -> None:
        self.rb.loads(path)


def naive_bytes_per_transition(batch: TensorDictBase) -> float:
    """Bytes of one transition stored with both observation and next observation images."""
    row = batch.reshape(-1)[:1].select(*KEEP, NEXT_PIX)
    return float(sum(v.numel() * v.element_size() for v in row.values(True, True)))
