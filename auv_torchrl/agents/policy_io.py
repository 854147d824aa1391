"""policy.pt: the trained actors of the three AUVs in one file, and the greedy policy that reads it back."""

from __future__ import annotations

import os
import tempfile
from dataclasses import asdict
from pathlib import Path

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.envs.utils import ExplorationType, set_exploration_type

from auv_torchrl.agents.sac import ACTION_KEY, OBS_KEYS, NetSpec, make_actor
from auv_torchrl.errors import CheckpointError

FORMAT = "auv-torchrl-policy/1"


class GreedyPolicy(TensorDictModuleBase):
    """Reads the env tensordict and writes ("agents", "action") one-hot [N, 6]: each AUV's most likely move."""

    def __init__(self, actor):
        super().__init__()
        self.actor = actor
        self.in_keys = list(OBS_KEYS)
        self.out_keys = [ACTION_KEY]

    @torch.no_grad()
    def forward(self, td: TensorDictBase) -> TensorDictBase:
        with set_exploration_type(ExplorationType.DETERMINISTIC):
            return self.actor(td)


def save_policy(path: str | Path, actor, spec: NetSpec, meta: dict | None = None) -> Path:
    """Write atomically (temp file + rename) the actor weights, on the CPU whatever device trained them (the file
    loads on a CPU-only machine), and everything needed to rebuild them."""
    state = {k: v.cpu() for k, v in actor.state_dict().items()}
    payload = {"format": FORMAT, "spec": asdict(spec), "state_dict": state, "meta": meta or {}}
    return _write_payload(path, payload)


def _write_payload(path: str | Path, payload: dict) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    os.close(fd)
    try:
        torch.save(payload, tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def read_policy_file(path: str | Path) -> dict:
    path = Path(path)
    if path.is_dir():  # a run dir
        path = path / "policy.pt"
    if not path.is_file():
        raise CheckpointError(f"policy checkpoint {path} does not exist")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as exc:
        raise CheckpointError(f"policy checkpoint {path} is corrupt or not a policy file: {exc}") from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise CheckpointError(f"policy checkpoint {path} is not an {FORMAT} file")
    return payload


def compose_policy(path: str | Path, sources: list, meta: dict | None = None) -> Path:
    """Write a policy.pt whose AUV i acts exactly as AUV i of `sources[i]` (policy.pt files or run dirs).

    The sources must share the network spec and the env they were trained in. The actors' per-agent
    parameters (MultiAgent nets, share_params=False: stacked on dim 0, under ".params.") are taken row by
    row; every other tensor (input scales) must be equal in all sources.
    """
    payloads = [read_policy_file(s) for s in sources]
    spec, env = payloads[0]["spec"], payloads[0]["meta"].get("env")
    if len(payloads) != spec["n_agents"]:
        raise CheckpointError(f"compose: {len(payloads)} sources for {spec['n_agents']} AUVs")
    for src, p in zip(sources[1:], payloads[1:], strict=True):
        if p["spec"] != spec:
            raise CheckpointError(f"compose: {src} has network spec {p['spec']}, {sources[0]} has {spec}")
        if p["meta"].get("env") != env:
            raise CheckpointError(f"compose: {src} was trained in another env config than {sources[0]}")
    state = {}
    for key, first in payloads[0]["state_dict"].items():
        if ".params." in key:
            state[key] = torch.stack([p["state_dict"][key][i] for i, p in enumerate(payloads)])
            continue
        for src, p in zip(sources[1:], payloads[1:], strict=True):
            if not torch.equal(p["state_dict"][key], first):
                raise CheckpointError(f"compose: shared tensor {key} differs between {sources[0]} and {src}")
        state[key] = first
    meta = {**(meta or {}), "env": env, "sources": [str(s) for s in sources]}
    return _write_payload(path, {"format": FORMAT, "spec": spec, "state_dict": state, "meta": meta})


def load_policy(path: str | Path, env=None) -> GreedyPolicy:
    """Rebuild the greedy multi-AUV policy of `path` (a policy.pt or a run dir).

    With `env`, its observation spec must match the one the policy was trained on (AUVs, camera size).
    """
    payload = read_policy_file(path)
    spec = NetSpec(**payload["spec"])
    if env is not None:
        check_env_matches(spec, env, path)
    actor = make_actor(spec.make())
    try:
        actor.load_state_dict(payload["state_dict"])
    except Exception as exc:
        raise CheckpointError(f"policy checkpoint {path} does not fit its own network spec: {exc}") from None
    actor.eval()
    policy = GreedyPolicy(actor)
    policy.meta = payload.get("meta", {})
    return policy


def check_env_matches(spec: NetSpec, env, path) -> None:
    shape = tuple(env.observation_spec[("agents", "observation", "pixels")].shape)
    want = (spec.n_agents, 3, spec.image_size, spec.image_size)
    if shape[-4:] != want:
        raise CheckpointError(
            f"policy checkpoint {path} was trained on pixels {want} (AUVs, C, H, W) but the env gives {shape}; "
            f"set env.n_agents={spec.n_agents} env.camera.size={spec.image_size}"
        )
