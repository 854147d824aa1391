"""Per-agent networks of the letter's Fig. 2: a CNN over the camera image, its features concatenated with the
current, position and pose vectors, then an MLP.

`StackedAgentNet` keeps one parameter set per AUV but runs all AUVs as one stacked (vmapped) computation
(torchrl `MultiAgentConvNet` / `MultiAgentMLP`, share_params=False, centralized=False). `LoopAgentNet` is the
same function as a Python loop over per-agent torchrl `ConvNet` / `MLP` (reference and benchmark baseline).
"""

from __future__ import annotations

import torch
from tensordict import TensorDict
from torch import nn
from torchrl.modules import MLP, ConvNet, MultiAgentConvNet, MultiAgentMLP

N_ACTIONS = 6
VECTOR_KEYS = ("current", "position", "pose")
DEFAULT_CNN = (8, 16, 32)
DEFAULT_MLP = (128, 128)
_KERNELS = (5, 3, 3, 3, 3)
_STRIDE = 2


def _cnn_kwargs(channels) -> dict:
    k = [_KERNELS[min(i, len(_KERNELS) - 1)] for i in range(len(channels))]
    return dict(
        num_cells=list(channels),
        kernel_sizes=k,
        strides=[_STRIDE] * len(channels),
        paddings=[kk // 2 for kk in k],
        activation_class=nn.ELU,
    )


def cnn_out_features(image_size: int, channels) -> int:
    size = image_size
    for kk in _cnn_kwargs(channels)["kernel_sizes"]:
        size = (size + 2 * (kk // 2) - kk) // _STRIDE + 1
    if size < 1:
        raise ValueError(f"camera of {image_size} px is too small for {len(channels)} conv layers")
    return int(channels[-1]) * size * size


class _Inputs(nn.Module):
    """uint8 pixels -> float in [0, 1]; vectors scaled to O(1) and concatenated.

    Position: x, y (metres along a ~100 m route) times `position_scale`, the height z (1 to 6.5 m inside the
    lost-track band) times `height_scale`: with one scale for all three, z * 0.02 varied by ~0.1 and the
    network could hardly see the quantity that ends most episodes."""

    def __init__(self, position_scale: float, height_scale: float | None = None):
        super().__init__()
        hs = position_scale if height_scale is None else height_scale
        scale = [1.0] * 3 + [position_scale] * 2 + [hs] + [1 / torch.pi] * 3
        self.register_buffer("vec_scale", torch.tensor(scale))

    def forward(self, pixels, current, position, pose):
        x = pixels.to(torch.float32) / 255.0
        v = torch.cat([current, position, pose], -1).to(torch.float32) * self.vec_scale
        return x, v


class StackedAgentNet(nn.Module):
    """[*, N, 3, H, W] uint8 + three [*, N, 3] vectors -> [*, N, out]; one parameter set per agent."""

    def __init__(
        self,
        n_agents: int,
        image_size: int,
        out_features: int = N_ACTIONS,
        cnn_channels=None,
        mlp_cells=None,
        position_scale: float = 0.02,
        height_scale: float | None = None,
        channels_last: bool = True,
    ):
        super().__init__()
        cnn_channels = tuple(cnn_channels or DEFAULT_CNN)
        mlp_cells = tuple(mlp_cells or DEFAULT_MLP)
        self.channels_last = channels_last  # agents_channels_last before the CNN (False: plain NCHW)
        self.inputs = _Inputs(position_scale, height_scale)
        self.cnn = MultiAgentConvNet(
            n_agents, centralized=False, share_params=False, in_features=3, **_cnn_kwargs(cnn_channels)
        )
        feat = cnn_out_features(image_size, cnn_channels)
        self.mlp = MultiAgentMLP(
            n_agent_inputs=feat + 9,
            n_agent_outputs=out_features,
            n_agents=n_agents,
            centralized=False,
            share_params=False,
            num_cells=list(mlp_cells),
            activation_class=nn.ELU,
        )

    def forward(self, pixels, current, position, pose):
        pixels = agents_channels_last(pixels) if self.channels_last else pixels
        x, v = self.inputs(pixels, current, position, pose)
        return self.mlp(torch.cat([self.cnn(x), v], -1))


def agents_channels_last(pixels: torch.Tensor) -> torch.Tensor:
    """[*, N, C, H, W] -> the same values and shape, laid out in memory as [*, H, W, N, C].

    vmap runs the N agents' convolutions as one convolution with groups=N over N*C channels; laid out
    channels-last over those N*C channels, oneDNN takes its fast grouped path instead of the NCHW one
    (measured: see docs/PERFORMANCE.md). Later layers inherit the layout from their inputs."""
    if pixels.dim() < 4:
        return pixels
    lead = pixels.shape[:-4]
    x = pixels.reshape(-1, *pixels.shape[-4:])
    x = x.permute(0, 3, 4, 1, 2).contiguous().permute(0, 3, 4, 1, 2)
    return x.view(*lead, *x.shape[1:])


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
        self.inputs = _Inputs(position_scale, height_scale)
        feat = cnn_out_features(image_size, cnn_channels)
        self.cnns = nn.ModuleList(
            ConvNet(in_features=3, **_cnn_kwargs(cnn_channels)) for _ in range(n_agents)
        )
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
