"""What the training hands to worker processes (spawn): the evaluation env and the policy.

Envs come from `auv_torchrl.envs.EnvFactory` (a collector worker's: `EnvFactory(cfg_container, threads=1)`);
everything here takes plain containers (picklable).
"""

from __future__ import annotations

from functools import partial

from torchrl.envs import Transform, TransformedEnv

from auv_torchrl.agents.sac import NetSpec, make_actor
from auv_torchrl.envs import EnvFactory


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
    return TransformedEnv(EnvFactory(cfg_container, threads=1)(), FixedEpisodeSeeds(seed, episodes))


def make_policy(env=None, *, spec: dict):
    """The stochastic multi-AUV actor (its weights are synced in by the collector / evaluator)."""
    return make_actor(NetSpec(**spec).make())


def policy_factory(spec: NetSpec):
    """`make_policy` bound to a network spec; callable with or without an env."""
    from dataclasses import asdict

    return partial(make_policy, spec=asdict(spec))
