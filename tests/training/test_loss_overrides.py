"""PerAgentDiscreteSACLoss overrides torchrl's private `DiscreteSACLoss._alpha_loss` (docs/ARCHITECTURE.md):
torchrl's forward must still call it, or the temperature loss would silently stop being per agent."""

import torch

from auv_torchrl.agents.sac import NetSpec, SACAgents
from auv_torchrl.envs import make_env


def test_discrete_sac_forward_calls_the_per_agent_alpha_loss():
    env = make_env(["env.camera.size=16", "env.max_steps=30"], seed=3)
    batch = env.rollout(20, break_when_any_done=False)
    env.close()
    torch.manual_seed(0)
    loss = SACAgents(
        NetSpec(image_size=16), lr=1e-3, gamma=0.98, tau=0.05, alpha_init=0.5, target_entropy=None
    ).loss
    calls, own = [], loss._alpha_loss
    loss._alpha_loss = lambda log_prob: calls.append(log_prob.shape) or own(log_prob)
    out = loss(batch)
    assert calls == [torch.Size([20, 3])]
    assert out["loss_alpha"].shape == out["loss_qvalue"].shape == (20, 3)  # one temperature loss per agent
