"""Schema of the `env` config group (owned by auv_torchrl.sim). Semantics: docs/SIM.md."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class CameraConfig:
    size: int = 64  # square image side, pixels
    backend: str = "opengl"  # opengl | raycast
    fovy: float = 90.0  # vertical field of view, degrees
    pitch_deg: float = 60.0  # downward tilt from the body's forward axis
    aim_at_pipe: bool = True  # roll each camera towards the pipe: atan(-offset / standoff), 0 for offset 0
    view_range: float = 12.0  # pipe_in_view: a pipe point farther than this (m) is lost in the murk
    fog_start: float = 3.0  # murky water: fog from this distance (m) ...
    fog_end: float = 15.0  # ... to fully opaque at this one
    # backend=raycast only (docs/CAMERA.md): the water between the camera and what it sees
    water: str = "fog"  # fog: OpenGL's linear fog above (the opengl look) | exponential: the optics below
    # exponential water, 1/m per (R, G, B): attenuation of the light, backscatter towards the water colour
    attenuation: list[float] = field(default_factory=lambda: [0.40, 0.14, 0.12])
    backscatter: list[float] = field(default_factory=lambda: [0.14, 0.14, 0.14])


@dataclass
class PipelineConfig:
    length: float = 100.0
    diameter: float = 0.5
    n_bends: int = 2
    max_bend_deg: float = 30.0
    min_bend_deg: float = 10.0
    bend_radius: float = 15.0  # bends are circular arcs of this radius (smooth route)
    segment_length: float = 2.0  # capsule chain: one capsule per segment_length metres
    route_seed: int | None = None  # None: a new route each episode, drawn from the env's RNG


@dataclass
class AUVConfig:
    length: float = 1.6
    diameter: float = 0.25
    cruise_speed: float = 2.0  # steady surge speed holding "front" in still water (m/s)
    sway_speed: float = 1.5  # steady speed holding "left"/"right" (m/s)
    heave_speed: float = 1.0  # steady speed holding "up"/"down" (m/s)
    # body-frame hydrodynamic damping, (surge, sway, heave): F = -(lin + quad |v_r|) v_r, v_r vs the water
    linear_damping: list[float] = field(default_factory=lambda: [20.0, 60.0, 60.0])
    quadratic_damping: list[float] = field(default_factory=lambda: [8.0, 200.0, 200.0])
    # (roll, pitch, yaw) angular damping, N m s/rad and N m s^2/rad^2
    angular_linear_damping: list[float] = field(default_factory=lambda: [4.0, 30.0, 30.0])
    angular_quadratic_damping: list[float] = field(default_factory=lambda: [2.0, 20.0, 20.0])
    mass: float = 80.0  # kg, neutrally buoyant (weight = buoyancy)
    metacentric_height: float = 0.05  # centre of buoyancy above centre of gravity (m): restoring moment
    pressure_centre_height: float = 0.01  # drag acts this far above the CG (m): current tilts the hull
    fin_yaw_gain: float = 5.0  # tail fins: yaw moment N = gain * max(u_r, 0) * v_r (weathervane), N s^2
    start_jitter: float = 0.5  # start position noise, +- m (x, y, z) around the formation slot
    start_yaw_jitter_deg: float = 5.0


@dataclass
class ThresholdConfig:
    max_lateral: float = 6.0  # |lateral error| above this: lost track
    min_vertical: float = 0.5  # vertical distance above the pipe top outside [min, max]: lost track
    max_vertical: float = 6.0
    success_radius: float = 3.0  # within this distance (m) of its target: success


@dataclass
class RewardConfig:
    """Weights of the `shaped` preset (the letter's r_d, r_t, r_c weights are fixed: 0.1, 0.01, 1)."""

    progress: float = 10.0  # per unit of route progress (0..1) gained in the step
    success: float = 10.0  # once, when the AUV reaches its target
    lost: float = -5.0  # once, on collision or lost track (the letter's r_c = -1 comes on top on collision)
    lateral: float = 0.1  # potential -lateral * |lateral error| (m): the letter's r_d weight, sideways


@dataclass
class EnvConfig:
    n_agents: int = 3
    offsets: list[float] = field(default_factory=lambda: [-3.0, 0.0, 3.0])  # m, + left of the pipe
    standoff: float = 2.0  # d_TH: vertical distance to the pipe top (m)
    control_dt: float = 0.5
    physics_dt: float = 0.05
    max_steps: int = 300
    reward: str = "shaped"  # shaped | paper_literal
    reward_weights: RewardConfig = field(default_factory=RewardConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    pipeline: PipelineConfig = field(default_factory=PipelineConfig)
    auv: AUVConfig = field(default_factory=AUVConfig)
    thresholds: ThresholdConfig = field(default_factory=ThresholdConfig)
    box_margin: float = 20.0  # the current field's operating box: route extent plus this margin (m)


def as_env_config(cfg) -> EnvConfig:
    """An EnvConfig dataclass from an EnvConfig, a DictConfig or a plain dict (typed and merged on the
    defaults; plain attributes are fast to read in the simulation's hot loop, DictConfig's are not)."""
    if isinstance(cfg, EnvConfig):
        return cfg
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    from auv_torchrl.errors import ConfigError

    try:
        merged = OmegaConf.merge(OmegaConf.structured(EnvConfig), cfg)
        return OmegaConf.to_object(merged)
    except OmegaConfBaseException as exc:
        raise ConfigError(f"invalid env config: {exc}") from None
