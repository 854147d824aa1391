"""TorchRL's step_mdp in one pass over plain TensorDicts.

`step_and_maybe_reset` builds the next root with torchrl's `_StepMDP`: per leaf it looks each entry up,
tests its type and sets it through TensorDict's checks, and it copies each sub-TensorDict twice. Over the
env's 21 leaves that is a visible share of a step (docs/SIM.md). `FastStepMDP` takes `_StepMDP`'s own key trees and
builds the same result from the entries' dicts (tested equal: the same keys, batch sizes, devices and tensor
objects, and new TensorDicts throughout). Data it was not written for (lazy stacks, non-tensor data, dim
names, compilation) go to `_StepMDP` itself."""

from __future__ import annotations

import torch
from tensordict import TensorDict
from torchrl.envs.utils import _StepMDP

_MISSING = object()


class _Fallback(Exception):
    pass


def _new(items: dict, like: TensorDict) -> TensorDict:
    return TensorDict._new_unsafe(items, batch_size=like._batch_size, device=like._device, nested=False)


def _plain(td) -> TensorDict:
    if type(td) is not TensorDict or td._td_dim_names is not None:
        raise _Fallback
    return td


def _copy(value):
    """What `value.copy()` is for a tensor collection (new TensorDicts, the same tensors)."""
    if type(value) is TensorDict:
        _plain(value)
        return _new({k: _copy(v) for k, v in value._tensordict.items()}, value)
    if not isinstance(value, torch.Tensor):
        raise _Fallback
    return value


def _exclude(tree: dict, td: TensorDict) -> TensorDict | None:
    """`_StepMDP._exclude`: td's entries, copied, less those `tree` names (None: a whole entry)."""
    items = {}
    for key, value in _plain(td)._tensordict.items():
        sub = tree.get(key, _MISSING)
        if sub is _MISSING:
            items[key] = _copy(value)
        elif sub is not None:
            value = _exclude(sub, value)
            if value is not None:
                items[key] = value
    return _new(items, td) if items else None


def _place(tree: dict, src: TensorDict, out: dict, allow_absent: bool) -> None:
    """`_StepMDP._grab_and_place` into `out`, a dict of new TensorDicts and tensors that may be changed."""
    entries = _plain(src)._tensordict
    for key, sub in tree.items():
        value = entries.get(key, _MISSING)
        if value is _MISSING:
            if not allow_absent:
                raise KeyError(f"key {key} not found.")
            continue
        if sub is None:
            out[key] = _copy(value)
            continue
        _plain(value)
        into = out.get(key)
        if into is None or type(into) is not TensorDict or into.batch_size != value.batch_size:
            into = _new({}, value)
        _place(sub, value, into._tensordict, allow_absent)
        out[key] = into


class FastStepMDP(_StepMDP):
    """`_StepMDP` (keep_other=True, as EnvBase builds it) with a one-pass path for plain TensorDicts."""

    def __call__(self, tensordict):
        if self.keep_other and not torch.compiler.is_compiling():
            try:
                return self._fast(tensordict)
            except _Fallback:
                pass
        return super().__call__(tensordict)

    def _fast(self, tensordict):
        next_td = _plain(tensordict)._tensordict.get("next")
        if next_td is None:
            raise _Fallback
        out = _exclude(self.exclude_from_root, tensordict)
        if out is None:
            out = _new({}, tensordict)
        _place(self.keys_from_next, next_td, out._tensordict, self._allow_absent_keys)
        return out
