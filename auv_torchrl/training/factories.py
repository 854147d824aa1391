"""Module-level factories handed to worker processes (spawn): envs, the eval env, the policy.

Everything they take is a plain container (picklable); configs are rebuilt as OmegaConf in the worker.
"""

from __future__ import annotations

import os
from functools import partial

import torch
from omegaconf import OmegaConf
from torchrl.envs import Transform, TransformedEnv

from auv_torchrl.agents.sac import NetSpec, make_actor


def _worker_setup() -> None:
    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    torch.set_num_threads(1)


def build_env(cfg):
    """The TorchRL env for a composed config (env + current + seed)."""
    from auv_torchrl.envs import make_env_from_cfg

    return make_env_from_cfg(cfg)


def env_factory(cfg_container: dict):
    """Training env in a collector worker."""
    _worker_setup()
    return build_env(OmegaConf.create(cfg_container))


class FixedEpisodeSeeds(Transform):
    """Before every reset, env.set_seed(seed + k) with k = 0, 1, ..., episodes - 1, 0, ...

    So each evaluation round of `episodes` episodes plays the same held-out episodes as
    `auv_torchrl.evaluation.evaluate_policy(env, policy, episodes, seed)`.
    """

    def __init__(self, seed: int, episodes: int):
        super().__init__()
        self.seed, self.episodes, self.k = int(seed), int(episodes), 0

    def _reset_env_preprocess(self, tensordict):
        self.parent.base_env.set_seed(self.seed + self.k)
        self.k = (self.k + 1) % self.episodes
        return tensordict

    def _reset(self, tensordict, tensordict_reset):
        return tensordict_reset


def eval_env_factory(cfg_container: dict, seed: int, episodes: int):
    """Evaluation env in the Evaluator's worker process: fixed held-out episode seeds."""
    _worker_setup()
    return TransformedEnv(build_env(OmegaConf.create(cfg_container)), FixedEpisodeSeeds(seed, episodes))


def make_policy(env=None, *, spec: dict):
    """The stochastic multi-AUV actor (its weights are synced in by the collector / evaluator)."""
    return make_actor(NetSpec(**spec).make())


def policy_factory(spec: NetSpec):
    """`make_policy` bound to a network spec; callable with or without an env."""
    from dataclasses import asdict

    return partial(make_policy, spec=asdict(spec))
