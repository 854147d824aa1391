"""Schemas of the training config groups (owned by auv_torchrl.training)."""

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
    target_entropy: float | None = None  # None: a working default for a 6-way categorical
    updates_per_batch: int = 1
    init_random_frames: int = 1000


@dataclass
class ModelConfig:
    cnn_channels: list[int] | None = None
    mlp_cells: list[int] | None = None


@dataclass
class CollectorConfig:
    total_frames: int = 100_000
    frames_per_batch: int = 200
    num_workers: int = 2


@dataclass
class BufferConfig:
    size: int = 100_000
    prefetch: int = 0


@dataclass
class LoggerConfig:
    backend: str = "csv"  # csv | wandb | tensorboard
    project: str = "auv-torchrl"
    group: str | None = None
    mode: str = "offline"


@dataclass
class CheckpointConfig:
    every_frames: int = 10_000
    keep: int = 2
