"""Agents: per-AUV discrete SAC networks and losses, and the trained-policy file (policy.pt).

`load_policy(path, env=None)` rebuilds the greedy policy of a training run (a policy.pt or a run dir); it
writes ("agents", "action") one-hot [N, 6] from the env tensordict. Baselines live in agents/baselines.py.
"""

from __future__ import annotations


def load_policy(path, env=None):
    from auv_torchrl.agents.policy_io import load_policy as _load

    return _load(path, env)


__all__ = ["load_policy"]
