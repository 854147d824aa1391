"""Schema of the `env` config group (owned by auv_torchrl.sim)."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class CameraConfig:
    size: int = 64
    backend: str = "opengl"  # opengl | raycast
    fovy: float = 90.0
    pitch_deg: float = 60.0  # downward tilt from the body's forward axis


@dataclass
class PipelineConfig:
    length: float = 100.0
    diameter: float = 0.5
    n_bends: int = 2
    max_bend_deg: float = 30.0
    route_seed: int | None = None  # None: a new route each episode, drawn from the env's RNG


@dataclass
class AUVConfig:
    length: float = 1.6
    diameter: float = 0.25
    cruise_speed: float = 2.0  # steady surge speed holding "front" in still water (m/s)
    sway_speed: float = 1.5
    heave_speed: float = 1.0


@dataclass
class ThresholdConfig:
    max_lateral: float = 6.0
    min_vertical: float = 0.5
    max_vertical: float = 6.0
    success_radius: float = 3.0


@dataclass
class EnvConfig:
    n_agents: int = 3
    offsets: list[float] = field(default_factory=lambda: [-3.0, 0.0, 3.0])
    standoff: float = 2.0
    control_dt: float = 0.5
    physics_dt: float = 0.05
    max_steps: int = 300
    reward: str = "shaped"  # shaped | paper_literal
    camera: CameraConfig = field(default_factory=CameraConfig)
    pipeline: PipelineConfig = field(default_factory=PipelineConfig)
    auv: AUVConfig = field(default_factory=AUVConfig)
    thresholds: ThresholdConfig = field(default_factory=ThresholdConfig)
