"""Reference implementations the benchmarks (and the tests) compare the product against.

- `LoopAgentNet`: the function of `agents.networks.StackedAgentNet`, agent by agent over torchrl `ConvNet` / `MLP`.
- `LoopSACAgents`: one stock torchrl `DiscreteSACLoss` per agent over its own single-agent networks, in a loop.
- `fake_batch`: a random stream shaped like the env's rollout, for replay and update timings.
"""

from __future__ import annotations

import re

import torch
from tensordict import TensorDict, TensorDictBase
from torch import nn
from torchrl.modules import MLP, ConvNet
from torchrl.objectives import SoftUpdate

from auv_torchrl.agents.networks import (
    DEFAULT_CNN,
    DEFAULT_MLP,
    N_ACTIONS,
    Inputs,
    StackedAgentNet,
    cnn_kwargs,
    cnn_out_features,
)
from auv_torchrl.agents.sac import (
    ALIVE_KEY,
    NetSpec,
    SACAgents,
    default_target_entropy,
    make_actor,
    make_loss,
    make_qvalue,
    masked_agent_mean,
)
from auv_torchrl.training.replay import VEC


def loop_net(spec: NetSpec, n_agents: int | None = None) -> LoopAgentNet:
    """The loop counterpart of `spec.make()`."""
    return LoopAgentNet(
        n_agents or spec.n_agents,
        spec.image_size,
        N_ACTIONS,
        spec.cnn_channels,
        spec.mlp_cells,
        spec.position_scale,
        spec.height_scale,
    )


class LoopAgentNet(nn.Module):
    """The same function as `StackedAgentNet`, computed agent by agent in a Python loop."""

    def __init__(
        self,
        n_agents: int,
        image_size: int,
        out_features: int = N_ACTIONS,
        cnn_channels=None,
        mlp_cells=None,
        position_scale: float = 0.02,
        height_scale: float | None = None,
    ):
        super().__init__()
        cnn_channels = tuple(cnn_channels or DEFAULT_CNN)
        mlp_cells = tuple(mlp_cells or DEFAULT_MLP)
        self.inputs = Inputs(position_scale, height_scale)
        feat = cnn_out_features(image_size, cnn_channels)
        self.cnns = nn.ModuleList(ConvNet(in_features=3, **cnn_kwargs(cnn_channels)) for _ in range(n_agents))
        self.mlps = nn.ModuleList(
            MLP(
                in_features=feat + 9,
                out_features=out_features,
                num_cells=list(mlp_cells),
                activation_class=nn.ELU,
            )
            for _ in range(n_agents)
        )

    def forward(self, pixels, current, position, pose):
        x, v = self.inputs(pixels, current, position, pose)
        outs = [
            mlp(torch.cat([cnn(x[..., i, :, :, :]), v[..., i, :]], -1))
            for i, (cnn, mlp) in enumerate(zip(self.cnns, self.mlps, strict=True))
        ]
        return torch.stack(outs, -2)

    @torch.no_grad()
    def copy_from(self, stacked: StackedAgentNet) -> LoopAgentNet:
        """Give agent i of this loop the parameters of agent i of `stacked`."""
        for i, (cnn, mlp) in enumerate(zip(self.cnns, self.mlps, strict=True)):
            TensorDict.from_module(cnn).data.copy_(stacked.cnn.params[i].data)
            TensorDict.from_module(mlp).data.copy_(stacked.mlp.params[i].data)
        return self


class LoopSACAgents:
    """Reference: one stock `DiscreteSACLoss` per agent over its own single-agent networks, in a loop."""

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
    ):
        target_entropy = default_target_entropy() if target_entropy is None else float(target_entropy)
        self.spec = spec
        self.losses_, self.updaters, self.opts = [], [], []
        for _ in range(spec.n_agents):
            loss = make_loss(
                make_actor(loop_net(spec, n_agents=1)),
                make_qvalue(loop_net(spec, n_agents=1)),
                n_agents=1,
                per_agent_alpha=False,
                gamma=gamma,
                alpha_init=alpha_init,
                target_entropy=target_entropy,
                min_alpha=min_alpha,
                max_alpha=max_alpha,
            )
            self.losses_.append(loss)
            self.updaters.append(SoftUpdate(loss, tau=tau))
            self.opts.append(
                [
                    torch.optim.Adam(loss.actor_network_params.parameters(), lr=lr),
                    torch.optim.Adam(loss.qvalue_network_params.parameters(), lr=lr),
                    torch.optim.Adam([loss.log_alpha], lr=lr),
                ]
            )

    @torch.no_grad()
    def copy_from(self, agents: SACAgents) -> LoopSACAgents:
        """Agent i of the loop gets agent i's actor, critics, targets and temperature from `agents`."""
        src = agents.loss
        for i, loss in enumerate(self.losses_):
            for name, agent_dim in (
                ("actor_network_params", 0),
                ("qvalue_network_params", 1),
                ("target_qvalue_network_params", 1),
            ):
                theirs = getattr(src, name).flatten_keys()
                for key, val in getattr(loss, name).flatten_keys().items():
                    if "vec_scale" in key:
                        continue
                    val.copy_(theirs[_stacked_key(key)].select(agent_dim, i))
            loss.log_alpha.copy_(src.log_alpha[i, 0])
        return self

    def losses(self, batch: TensorDictBase, i: int) -> dict[str, torch.Tensor]:
        sub = agent_slice(batch, i)
        out = self.losses_[i](sub)
        mask = sub.get(ALIVE_KEY).reshape(out["loss_qvalue"].shape)
        return {k: masked_agent_mean(out[k], mask)[0] for k in ("loss_actor", "loss_qvalue", "loss_alpha")}

    def update(self, batch: TensorDictBase) -> None:
        for i in range(self.spec.n_agents):
            res = self.losses(batch, i)
            total = res["loss_actor"] + res["loss_qvalue"] + res["loss_alpha"]
            for opt in self.opts[i]:
                opt.zero_grad(set_to_none=True)
            total.backward()
            for opt in self.opts[i]:
                opt.step()
            self.updaters[i].step()


def _stacked_key(loop_key: str) -> str:
    """'...cnns.0.<layer>.w' (single-agent loop net) -> '...cnn.params.<layer>.w' (stacked net)."""
    return re.sub(r"(cnn|mlp)s\.0\.", r"\1.params.", loop_key)


def fake_batch(t_len: int, n_agents: int = 3, size: int = 16, done_at=(), seed: int = 0) -> TensorDict:
    """A stream shaped like the env's rollout ([T]) whose next obs are the following obs within an episode."""
    g = torch.Generator().manual_seed(seed)
    frames = torch.randint(0, 256, (t_len + 1, n_agents, 3, size, size), dtype=torch.uint8, generator=g)
    vec = {k: torch.randn(t_len + 1, n_agents, 3, generator=g) for k in VEC}
    done = torch.zeros(t_len, 1, dtype=torch.bool)
    for d in done_at:
        done[d] = True
    obs = dict(pixels=frames[:-1], **{k: v[:-1] for k, v in vec.items()})
    nxt = dict(pixels=frames[1:].clone(), **{k: v[1:] for k, v in vec.items()})
    for d in done_at:  # after a reset the next row's obs is a fresh frame, not the terminal one
        if d + 1 < t_len:
            obs["pixels"][d + 1] = torch.randint(0, 256, frames.shape[1:], dtype=torch.uint8, generator=g)
    act = torch.nn.functional.one_hot(torch.randint(6, (t_len, n_agents), generator=g), 6).bool()
    ag_done = done[:, None, :].expand(t_len, n_agents, 1).clone()
    agents = TensorDict(
        observation=TensorDict(obs, [t_len, n_agents]),
        action=act,
        alive=torch.ones(t_len, n_agents, 1, dtype=torch.bool),
        batch_size=[t_len, n_agents],
    )
    nagents = TensorDict(
        observation=TensorDict(nxt, [t_len, n_agents]),
        reward=torch.randn(t_len, n_agents, 1, generator=g),
        done=ag_done,
        terminated=ag_done.clone(),
        truncated=torch.zeros_like(ag_done),
        batch_size=[t_len, n_agents],
    )
    return TensorDict(
        agents=agents,
        next=TensorDict(agents=nagents, done=done, batch_size=[t_len]),
        done=torch.zeros_like(done),
        batch_size=[t_len],
    )


def agent_slice(batch: TensorDictBase, i: int) -> TensorDictBase:
    """The batch restricted to agent i (agent dim kept, of size 1)."""
    out = batch.clone(False)
    for prefix in ((), ("next",)):
        key = (*prefix, "agents")
        if key in batch.keys(True):
            agents = batch.get(key)
            out.set(key, agents[..., i : i + 1])
    return out
