"""Per-agent networks of the letter's Fig. 2: a CNN over the camera image, its features concatenated with the
current, position and pose vectors, then an MLP.

`StackedAgentNet` keeps one parameter set per AUV (torchrl `MultiAgentConvNet` / `MultiAgentMLP`,
share_params=False, centralized=False) and runs all AUVs as one stacked computation: by default
`grouped_forward`, grouped convolutions and batched matmuls over those stacked parameters, which also runs the
twin critics as one computation; `grouped=False` gives the torchrl modules' own vmapped forward. The same function as a Python
loop over per-agent torchrl `ConvNet` / `MLP` is the benchmarks' reference (auv_torchrl.bench.reference).
"""

from __future__ import annotations

import contextlib
import math

import torch
import torch.nn.functional as F
from tensordict import TensorDictBase
from torch import nn
from torchrl.modules import MultiAgentConvNet, MultiAgentMLP

N_ACTIONS = 6
VECTOR_KEYS = ("current", "position", "pose")
DEFAULT_CNN = (8, 16, 32)
DEFAULT_MLP = (128, 128)
_KERNELS = (5, 3, 3, 3, 3)
_STRIDE = 2


def cnn_kwargs(channels) -> dict:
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
    for kk in cnn_kwargs(channels)["kernel_sizes"]:
        size = (size + 2 * (kk // 2) - kk) // _STRIDE + 1
    if size < 1:
        raise ValueError(f"camera of {image_size} px is too small for {len(channels)} conv layers")
    return int(channels[-1]) * size * size


class Inputs(nn.Module):
    """uint8 pixels -> float in [0, 1]; vectors scaled to O(1) and concatenated.

    Position: x, y (metres along a ~100 m route) times `position_scale`, the height z (1 to 6.5 m inside the
    lost-track band) times `height_scale`, so that the height, which ends most episodes, spans O(1) too."""

    def __init__(self, position_scale: float, height_scale: float | None = None):
        super().__init__()
        hs = position_scale if height_scale is None else height_scale
        scale = [1.0] * 3 + [position_scale] * 2 + [hs] + [1 / torch.pi] * 3
        self.register_buffer("vec_scale", torch.tensor(scale))

    def forward(self, pixels, current, position, pose):
        return pixels.to(torch.float32) / 255.0, _vectors(current, position, pose) * self.vec_scale


def _vectors(current, position, pose) -> torch.Tensor:
    """Three [*, N, 3] vectors -> one float [*, N, 9], before `vec_scale`."""
    return torch.cat([current, position, pose], -1).to(torch.float32)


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
        grouped: bool = True,
    ):
        super().__init__()
        cnn_channels = tuple(cnn_channels or DEFAULT_CNN)
        mlp_cells = tuple(mlp_cells or DEFAULT_MLP)
        self.grouped = grouped  # grouped_forward (False: torchrl's vmapped modules)
        self.inputs = Inputs(position_scale, height_scale)
        self.cnn = MultiAgentConvNet(
            n_agents, centralized=False, share_params=False, in_features=3, **cnn_kwargs(cnn_channels)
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
        if self.grouped:
            params = {"cnn": self.cnn.params, "mlp": self.mlp.params, "vec_scale": self.inputs.vec_scale}
            return grouped_forward(params, pixels, current, position, pose)
        x, v = self.inputs(agents_channels_last(pixels), current, position, pose)
        return self.mlp(torch.cat([self.cnn(x), v], -1))


_pixel_scope: list = [None]  # {id: (uint8 tensor, float form)} inside `reuse_pixels`, else None


@contextlib.contextmanager
def reuse_pixels():
    """Inside, each pixel tensor is converted to float once: an update converts each observation batch twice
    (the actor and the critics; the actor and the target critics on the next observations). Scoped to one loss computation, whose batch does not change; outside, nothing is kept."""
    outer = _pixel_scope[0]
    _pixel_scope[0] = {} if outer is None else outer
    try:
        yield
    finally:
        _pixel_scope[0] = outer


def _float_pixels(pixels: torch.Tensor) -> torch.Tensor:
    """uint8 [*B, N, 3, H, W] -> float [B, N*3, H, W] in [0, 1], laid out in memory as [B, H, W, N*3]."""
    scope = _pixel_scope[0]
    if scope is not None and id(pixels) in scope:
        return scope[id(pixels)][1]
    n, h, w = pixels.shape[-4], pixels.shape[-2], pixels.shape[-1]
    px = pixels.reshape(-1, n, 3, h, w)
    x = torch.empty(px.shape[0], h, w, n, 3, dtype=torch.float32, device=pixels.device)
    # written into its layout, not agents_channels_last + .to: that gives a batch of 1 other strides (other bits)
    x.copy_(px.permute(0, 3, 4, 1, 2)).div_(255.0)
    out = x.view(px.shape[0], h, w, n * 3).permute(0, 3, 1, 2)
    if scope is not None:
        scope[id(pixels)] = (pixels, out)  # holding the tensor keeps its id from being reused
    return out


def _layers(params: TensorDictBase) -> list[tuple[torch.Tensor, torch.Tensor]]:
    """(weight, bias) of each layer of a torchrl ConvNet / MLP's stacked params, in order."""
    return [(params[k]["weight"], params[k]["bias"]) for k in sorted(params.keys(), key=int)]


def grouped_forward(params, pixels, current, position, pose, n_sets: int = 0) -> torch.Tensor:
    """`StackedAgentNet`'s function on its stacked parameters, as grouped convolutions and batched matmuls.

    params: {"cnn": ConvNet params, "mlp": MLP params, "vec_scale": [*S, 9]}, each leaf [*S, N, ...]. S
    (`n_sets` dims) stacks whole parameter sets that see the same inputs: torchrl's twin critics, S = [2].
    Returns [*S, *B, N, out]. Each conv layer is one `conv2d` with a group per (agent, set), channels-last
    (oneDNN's NCHW grouped path is several times slower); the first layer's groups are the agents, whose
    pixels all sets share. Vmapping the torchrl modules instead moves the vmapped dims around each op and
    copies the pixels per critic (docs/TRAINING.md, measurements). Same values within float tolerance (tested)."""
    n, lead = pixels.shape[-4], pixels.shape[:-4]
    convs, linears = _layers(params["cnn"]), _layers(params["mlp"])
    sets = convs[0][0].shape[:n_sets]
    m = math.prod(sets)

    def per_group(t):  # [*S, N, ...] -> [N * M, ...], agent-major
        t = t.movedim(n_sets, 0) if n_sets else t
        return t.reshape(n * m, *t.shape[n_sets + 1 :])

    x = _float_pixels(pixels)
    b = x.shape[0]
    for i, (weight, bias) in enumerate(convs):
        weight, bias = per_group(weight), per_group(bias)
        first = i == 0 and torch.is_grad_enabled() and not x.requires_grad
        conv = _FirstConv.apply if first else _conv
        x = conv(x, weight.reshape(-1, *weight.shape[2:]), bias.reshape(-1), n if i == 0 else n * m)
        x = F.elu(x, inplace=True)  # conv2d's backward needs its input, ELU's its result
    feat = x.reshape(b, n * m, -1)  # each group's [C, H', W'] flattened, as torchrl's SquashDims

    vec = _vectors(current, position, pose).reshape(b, n, 1, 9) * params["vec_scale"].reshape(m, 9)
    vec = vec.reshape(b, n * m, 9)
    y = torch.cat([feat, vec], -1).transpose(0, 1)  # [N*M, B, in]
    for i, (weight, bias) in enumerate(linears):
        y = torch.baddbmm(per_group(bias).unsqueeze(1), y, per_group(weight).transpose(-1, -2))
        if i < len(linears) - 1:
            y = F.elu(y, inplace=True)
    y = y.view(n, m, b, -1).permute(1, 2, 0, 3)  # [M, B, N, out]
    return y.reshape(*sets, *lead, n, y.shape[-1])


def _conv(x, weight, bias, groups):
    return F.conv2d(x, weight, bias, stride=_STRIDE, padding=weight.shape[-1] // 2, groups=groups)


class _FirstConv(torch.autograd.Function):
    """The first layer's grouped convolution, its weight gradient computed group by group.

    The pixels need no gradient, so the backward is the weights' alone. oneDNN runs the grouped one over 3 input
    channels per group on its slower gemm path; group by group it takes the plain convolution's (docs/TRAINING.md).
    Same gradient within float tolerance (tested against the vmapped modules)."""

    @staticmethod
    def forward(x, weight, bias, groups):
        return _conv(x, weight, bias, groups)

    @staticmethod
    def setup_context(ctx, inputs, output):
        x, weight, _, ctx.groups = inputs
        ctx.save_for_backward(x, weight)

    @staticmethod
    def backward(ctx, grad):
        x, weight = ctx.saved_tensors
        g, k = ctx.groups, weight.shape[-1]
        ci, co = x.shape[1] // g, weight.shape[0] // g
        grads = [
            torch.ops.aten.convolution_backward(
                grad[:, j * co : (j + 1) * co],
                x[:, j * ci : (j + 1) * ci],
                weight[j * co : (j + 1) * co],
                [co],
                [_STRIDE] * 2,
                [k // 2] * 2,
                [1, 1],
                False,
                [0, 0],
                1,
                [False, True, True],
            )[1:]
            for j in range(g)
        ]
        return None, torch.cat([w for w, _ in grads]), torch.cat([b for _, b in grads]), None


def agents_channels_last(pixels: torch.Tensor) -> torch.Tensor:
    """[*, N, C, H, W] -> the same values and shape, laid out in memory as [*, H, W, N, C].

    vmap runs the N agents' convolutions as one convolution with groups=N over N*C channels; laid out
    channels-last over those N*C channels, oneDNN takes its fast grouped path instead of the NCHW one
    (docs/TRAINING.md, measurements). Later layers inherit the layout from their inputs."""
    if pixels.dim() < 4:
        return pixels
    lead = pixels.shape[:-4]
    x = pixels.reshape(-1, *pixels.shape[-4:])
    x = x.permute(0, 3, 4, 1, 2).contiguous().permute(0, 3, 4, 1, 2)
    return x.view(*lead, *x.shape[1:])
