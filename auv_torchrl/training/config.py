"""Schemas of the training config groups (owned by auv_torchrl.training). YAML under conf/ holds the defaults."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class AlgoConfig:
    name: str = "discrete_sac"
    lr: float = 3e-4
    batch_size: int = 256
    gamma: float = 0.99
    tau: float = 0.005
    alpha_init: float = 1.0
    target_entropy: float | None = None  # None: 0.6 * ln 6 = 1.08 nats, a working value for 6 moves
    min_alpha: float = 1e-4  # temperature floor (the paper's target entropy -6 drives alpha here)
    max_alpha: float | None = None
    updates_per_batch: int = 1  # gradient steps per collected batch (all agents in one stacked step)
    init_random_frames: int = 1000  # uniform-random moves before the first update
    front_bias: float = 0.0  # added to the initial `front` logit of every actor (docs/TRAINING.md)
    critic_warmup_updates: int = 0  # the run's first N updates train the critics only (warm starts)


@dataclass
class ModelConfig:
    cnn_channels: list[int] | None = None  # None: [8, 16, 32] (5x5, 3x3, 3x3, stride 2)
    mlp_cells: list[int] | None = None  # None: [128, 128]
    position_scale: float = 0.02  # position x, y metres -> O(1) network inputs
    height_scale: float | None = None  # position z; None: position_scale


@dataclass
class CollectorConfig:
    total_frames: int = 100_000  # env steps (each moves all AUVs)
    frames_per_batch: int = 200  # env steps per collected batch, over all workers
    num_workers: int = 2  # sync: 1 -> Collector, >= 2 -> MultiSyncCollector; not sync: MultiAsyncCollector
    # false: workers keep stepping while the learner updates (MultiAsyncCollector; each batch comes from one
    # worker, its policy up to a batch or two behind the learner's); true: workers wait during the updates
    sync: bool = True
    torch_threads: int = 1  # intra-op threads of the learner process
    # a curriculum in one run: the first start_frames frames are collected at current.intensity=start_intensity
    # (fixed, no intensity_range), the rest at current.*; evaluation always uses current.*
    start_intensity: float | None = None
    start_frames: int = 0
    # the chance that a training episode's current has v (north) negated (current.flip_v_prob in the workers
    # only): each outer AUV then also trains on the side the current comes from; evaluation never flips
    flip_current_v: float = 0.5


@dataclass
class BufferConfig:
    size: int = 100_000  # transitions
    prefetch: int = 0
    compact: bool = True  # store each image once (see auv_torchrl/training/replay.py)
    scratch_dir: str | None = None  # None: <run dir>/replay


@dataclass
class LoggerConfig:
    backend: str = "csv"  # csv | wandb | tensorboard
    project: str = "auv-torchrl"
    group: str | None = None  # None: the sweep (multirun) directory name, if any
    mode: str = "offline"  # wandb mode, set per job and restored afterwards
    log_every_frames: int = 1000


@dataclass
class CheckpointConfig:
    every_frames: int = 10_000
    keep: int = 2
    save_buffer: bool = True
