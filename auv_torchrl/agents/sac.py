"""Per-agent discrete SAC: each AUV its own actor, twin Q critics with targets, temperature and optimizer state.

All three agents run as one stacked computation (see networks.py) inside one torchrl `DiscreteSACLoss`.
`DiscreteSACLoss` keeps one scalar `log_alpha`; `PerAgentDiscreteSACLoss` makes it a [N, 1] parameter (one
temperature per agent: it broadcasts over the [B, N, 6] log-probabilities) and reduces the temperature loss
per agent. Losses are computed with reduction "none" ([B, N]), masked by ("agents", "alive") and averaged per
agent, then summed over agents, so agent i's gradient is exactly the gradient of agent i's own loss. Adam is
per-coordinate, so one Adam over the stacked [N, ...] parameters is N independent Adams (no gradient-norm
clipping, which would couple the agents).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.modules import OneHotCategorical, ProbabilisticActor
from torchrl.objectives import DiscreteSACLoss, SoftUpdate, ValueEstimators

from auv_torchrl.agents.networks import (
    N_ACTIONS,
    VECTOR_KEYS,
    StackedAgentNet,
    grouped_forward,
    reuse_pixels,
)

FRONT = 4  # sim ACTIONS: 0 up, 1 down, 2 left, 3 right, 4 front, 5 back
OBS_KEYS = [("agents", "observation", k) for k in ("pixels", *VECTOR_KEYS)]
ACTION_KEY = ("agents", "action")
ALIVE_KEY = ("agents", "alive")
LOSS_KEYS = dict(
    action=ACTION_KEY,
    action_value=("agents", "action_value"),
    reward=("agents", "reward"),
    done=("agents", "done"),
    terminated=("agents", "terminated"),
    value=("agents", "state_value"),
)


def default_target_entropy() -> float:
    """A working target for a 6-way categorical: 60% of the maximum entropy ln 6 (about 1.08 nats)."""
    return 0.6 * math.log(N_ACTIONS)


@dataclass
class NetSpec:
    n_agents: int = 3
    image_size: int = 64
    cnn_channels: tuple | None = None
    mlp_cells: tuple | None = None
    position_scale: float = 0.02
    height_scale: float | None = None  # None: position_scale (the vec_scale buffer travels in the state dict)

    def make(self, n_agents: int | None = None) -> nn.Module:
        return StackedAgentNet(
            n_agents or self.n_agents,
            self.image_size,
            N_ACTIONS,
            self.cnn_channels,
            self.mlp_cells,
            self.position_scale,
            self.height_scale,
        )


def make_actor(net: nn.Module) -> ProbabilisticActor:
    """Writes ("agents", "action") one-hot [*, N, 6]; mode = argmax under DETERMINISTIC exploration."""
    module = TensorDictModule(net, in_keys=OBS_KEYS, out_keys=[("agents", "logits")])
    return ProbabilisticActor(
        module,
        in_keys={"logits": ("agents", "logits")},
        out_keys=[ACTION_KEY],
        distribution_class=OneHotCategorical,
        return_log_prob=False,
    )


def policy_copy(actor: nn.Module, device: torch.device | str) -> nn.Module:
    """A copy of `actor` on `device` for the collectors and the evaluator (`sync_policy` refreshes it)."""
    return copy.deepcopy(actor).to(device)


def sync_policy(policy: nn.Module, actor: nn.Module) -> TensorDictBase:
    """Copy the learner's `actor` weights into `policy` (its `policy_copy`, on another device) in place; return
    the copy's weights, for the collector's `update_policy_weights_`."""
    weights = TensorDict.from_module(policy).data
    weights.update_(TensorDict.from_module(actor).data)
    return weights


def make_qvalue(net: nn.Module) -> TensorDictModule:
    return TensorDictModule(net, in_keys=OBS_KEYS, out_keys=[LOSS_KEYS["action_value"]])


class PerAgentDiscreteSACLoss(DiscreteSACLoss):
    """`DiscreteSACLoss` with one temperature per agent (log_alpha of shape [N, 1])."""

    def __init__(self, *args, n_agents: int, alpha_init: float, **kwargs):
        super().__init__(*args, alpha_init=alpha_init, **kwargs)
        device = self.log_alpha.device
        del self.log_alpha
        self.log_alpha = nn.Parameter(torch.full((n_agents, 1), math.log(alpha_init), device=device))

    def _make_vmap(self):
        """Both critics as one grouped computation over their stacked parameters (`grouped_forward`) where
        torchrl vmaps the critic module over them, unless the critic is `grouped=False`: same values within
        float tolerance (tested; its speed: docs/TRAINING.md, measurements)."""
        super()._make_vmap()
        self._vmapped_qvalues = self._vmap_qnetworkN0
        self._vmap_qnetworkN0 = self._qvalues

    def _qvalues(self, tensordict: TensorDictBase, params: TensorDictBase) -> TensorDictBase:
        net = self.qvalue_network.module
        if not (isinstance(net, StackedAgentNet) and net.grouped):
            return self._vmapped_qvalues(tensordict, params)
        p = params["module"]
        values = grouped_forward(
            {"cnn": p["cnn", "params"], "mlp": p["mlp", "params"], "vec_scale": p["inputs", "vec_scale"]},
            *(tensordict.get(k) for k in OBS_KEYS),
            n_sets=1,
        )
        key = self.tensor_keys.action_value
        return TensorDict({key: values}, batch_size=[*params.batch_size, *tensordict.batch_size])

    def _alpha_loss(self, log_prob: torch.Tensor) -> torch.Tensor:
        # log_prob: [*, N] expected log-probability of each agent's policy
        return -self.log_alpha.squeeze(-1) * (log_prob + self.target_entropy)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """DiscreteSACLoss.forward with the critics run once over the observations.

        Its qvalue_loss runs both critics on the observations; its actor_loss runs them again on the same
        tensors with detached copies of the same parameters, for values it uses as constants. Here that second
        call returns the first call's values, detached: the same numbers (the losses, gradients and parameters
        are bit-identical, tested), 2 of the update's 8 network passes fewer (docs/TRAINING.md, measurements)."""
        vmapped = self._vmap_qnetworkN0
        online, detached = self.qvalue_network_params, self._cached_detached_qvalue_params
        in_keys = self.qvalue_network.in_keys
        memo = {}

        def qvalues(td, params):
            key = tuple(id(td.get(k)) for k in in_keys)
            if params is detached and memo.get("key") == key:
                return memo["out"].detach()
            out = vmapped(td, params)
            if params is online:
                memo.update(key=key, out=out)
            return out

        self._vmap_qnetworkN0 = qvalues
        try:
            return super().forward(tensordict)
        finally:
            self._vmap_qnetworkN0 = vmapped


def make_loss(
    actor,
    qvalue,
    *,
    n_agents: int,
    per_agent_alpha: bool,
    gamma: float,
    alpha_init: float,
    target_entropy: float,
    min_alpha: float | None,
    max_alpha: float | None,
):
    kw = dict(
        action_space="one-hot",
        num_actions=N_ACTIONS,
        num_qvalue_nets=2,
        loss_function="smooth_l1",
        alpha_init=alpha_init,
        min_alpha=min_alpha,
        max_alpha=max_alpha,
        target_entropy=target_entropy,
        reduction="none",
        scalar_output_mode="exclude",
    )
    loss = (
        PerAgentDiscreteSACLoss(actor, qvalue, n_agents=n_agents, **kw)
        if per_agent_alpha
        else DiscreteSACLoss(actor, qvalue, **kw)
    )
    loss.set_keys(**LOSS_KEYS)
    loss.make_value_estimator(ValueEstimators.TD0, gamma=gamma)
    return loss


def masked_agent_mean(x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """[B, N] -> [N]: mean over the rows where the agent was alive (0 where it never was)."""
    m = mask.to(x.dtype)
    return (x * m).sum(0) / m.sum(0).clamp_min(1.0)


class SACAgents(nn.Module):
    """Three AUV agents (actors, twin critics, targets, temperatures) and their optimizers, all on `device`
    (the networks are initialised on the CPU and then moved, so a seed gives the same weights on any device)."""

    def __init__(
        self,
        spec: NetSpec,
        *,
        lr: float,
        gamma: float,
        tau: float,
        alpha_init: float,
        target_entropy: float | None,
        min_alpha: float | None = 1e-4,
        max_alpha: float | None = None,
        front_bias: float = 0.0,
        actor_ema: float | None = None,
        device: torch.device | str = "cpu",
    ):
        super().__init__()
        self.spec = spec
        self.device = torch.device(device)
        target_entropy = default_target_entropy() if target_entropy is None else float(target_entropy)
        net = spec.make()
        if front_bias:
            # exploration prior, no privileged input: the initial policy favours `front` (the move that makes
            # progress) instead of a uniform draw whose up/down/left/right walk leaves the band in ~11 steps
            with torch.no_grad():
                net.mlp.params[max(net.mlp.params.keys(), key=int)]["bias"][:, FRONT] += front_bias
        self.actor = make_actor(net.to(self.device))
        self.loss = make_loss(
            self.actor,
            make_qvalue(spec.make().to(self.device)),
            n_agents=spec.n_agents,
            per_agent_alpha=True,
            gamma=gamma,
            alpha_init=alpha_init,
            target_entropy=target_entropy,
            min_alpha=min_alpha,
            max_alpha=max_alpha,
        )
        self.loss.to(self.device)  # temperatures and target critics too, before the optimizers see them
        self.target_updater = SoftUpdate(self.loss, tau=tau)
        self.optim_actor = torch.optim.Adam(self.loss.actor_network_params.parameters(), lr=lr)
        self.optim_critic = torch.optim.Adam(self.loss.qvalue_network_params.parameters(), lr=lr)
        self.optim_alpha = torch.optim.Adam([self.loss.log_alpha], lr=lr)
        self.actor_ema = None if actor_ema is None else float(actor_ema)
        if self.actor_ema is not None:  # evaluated and exported in place of the learner's actor
            self.avg_actor = copy.deepcopy(self.actor).requires_grad_(False)

    @property
    def eval_actor(self) -> nn.Module:
        """The actors that are evaluated and exported: with actor_ema, the exponential moving average of the
        learner's over its updates (weight `1 - actor_ema` for the newest), else the learner's own."""
        return self.actor if self.actor_ema is None else self.avg_actor

    @torch.no_grad()
    def _average_actor(self) -> None:
        for avg, new in zip(self.avg_actor.parameters(), self.actor.parameters(), strict=True):
            avg.lerp_(new, 1.0 - self.actor_ema)
        for avg, new in zip(self.avg_actor.buffers(), self.actor.buffers(), strict=True):
            avg.copy_(new)

    def fit_state(self, state: dict) -> dict:
        """A checkpoint's agents state for these agents: without an averaged actor (a run without actor_ema)
        the average starts from the checkpoint's actor; one these agents do not keep is left out. The loss's
        scalar buffers are its settings (target entropy, temperature bounds, alpha_init, gamma): these agents'
        own, from their config, not the checkpoint's, so a warm start can change them."""
        state = dict(state)
        state.update(
            {k: b.clone() for k, b in self.named_buffers() if k.startswith("loss.") and b.dim() == 0}
        )
        has_avg = any(k.startswith("avg_actor.") for k in state)
        if self.actor_ema is not None and not has_avg:
            state.update({"avg_" + k: v for k, v in state.items() if k.startswith("actor.")})
        elif self.actor_ema is None and has_avg:
            state = {k: v for k, v in state.items() if not k.startswith("avg_actor.")}
        return state

    @property
    def optimizers(self):
        return {
            "optim_actor": self.optim_actor,
            "optim_critic": self.optim_critic,
            "optim_alpha": self.optim_alpha,
        }

    def losses(self, batch: TensorDictBase, actor: bool = True) -> dict[str, torch.Tensor]:
        """Per-agent losses [N] on a sampled batch (dead rows masked out); actor=False: the critics' only."""
        with reuse_pixels():
            if actor:
                out = self.loss(batch)
            else:  # the actor and temperature losses need a forward pass of their own: skip it
                out = {"loss_qvalue": self.loss.qvalue_loss(batch)[0]}
        mask = batch.get(ALIVE_KEY).reshape(out["loss_qvalue"].shape)
        res = {k: masked_agent_mean(v, mask) for k, v in out.items()}
        res["alpha"] = self.loss.log_alpha.detach().exp().reshape(-1)
        return res

    def update(self, batch: TensorDictBase, actor: bool = True) -> dict[str, torch.Tensor]:
        """One gradient step of every agent; actor=False: the critics only (actors and temperatures kept)."""
        res = self.losses(batch, actor)
        total = (
            (res["loss_actor"] + res["loss_qvalue"] + res["loss_alpha"]).sum()
            if actor
            else res["loss_qvalue"].sum()
        )
        opts = list(self.optimizers.values()) if actor else [self.optim_critic]
        for opt in self.optimizers.values():
            opt.zero_grad(set_to_none=True)
        total.backward()
        for opt in opts:
            opt.step()
        self.target_updater.step()
        if actor and self.actor_ema is not None:
            self._average_actor()
        return {k: v.detach() for k, v in res.items()}
