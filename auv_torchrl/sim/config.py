"""Schema of the `env` config group (owned by auv_torchrl.sim): names and types; the values are in
conf/env/default.yaml. Semantics: docs/SIM.md."""

from __future__ import annotations

from dataclasses import dataclass

from omegaconf import MISSING


@dataclass
class CameraConfig:
    size: int = MISSING  # square image side, pixels
    backend: str = MISSING  # opengl | raycast
    fovy: float = MISSING  # vertical field of view, degrees
    pitch_deg: float = MISSING  # downward tilt from the body's forward axis
    aim_at_pipe: bool = MISSING  # roll each camera towards the pipe: atan(-offset / standoff), 0 for offset 0
    view_range: float = MISSING  # pipe_in_view: a pipe point farther than this (m) is lost in the murk
    fog_start: float = MISSING  # murky water: fog from this distance (m) ...
    fog_end: float = MISSING  # ... to fully opaque at this one
    # backend=raycast only (docs/CAMERA.md): the water between the camera and what it sees
    water: str = MISSING  # fog: OpenGL's linear fog above (the opengl look) | exponential: the optics below
    # exponential water, 1/m per (R, G, B): attenuation of the light, backscatter towards the water colour
    attenuation: list[float] = MISSING
    backscatter: list[float] = MISSING


@dataclass
class PipelineConfig:
    length: float = MISSING
    diameter: float = MISSING
    n_bends: int = MISSING
    max_bend_deg: float = MISSING
    min_bend_deg: float = MISSING
    bend_radius: float = MISSING  # bends are circular arcs of this radius (smooth route)
    segment_length: float = MISSING  # capsule chain: one capsule per segment_length metres
    route_seed: int | None = MISSING  # None: a new route each episode, drawn from the env's RNG


@dataclass
class AUVConfig:
    length: float = MISSING
    diameter: float = MISSING
    cruise_speed: float = MISSING  # steady surge speed holding "front" in still water (m/s)
    sway_speed: float = MISSING  # steady speed holding "left"/"right" (m/s)
    heave_speed: float = MISSING  # steady speed holding "up"/"down" (m/s)
    # body-frame hydrodynamic damping, (surge, sway, heave): F = -(lin + quad |v_r|) v_r, v_r vs the water
    linear_damping: list[float] = MISSING
    quadratic_damping: list[float] = MISSING
    # (roll, pitch, yaw) angular damping, N m s/rad and N m s^2/rad^2
    angular_linear_damping: list[float] = MISSING
    angular_quadratic_damping: list[float] = MISSING
    mass: float = MISSING  # kg, neutrally buoyant (weight = buoyancy)
    metacentric_height: float = MISSING  # centre of buoyancy above centre of gravity (m): restoring moment
    pressure_centre_height: float = MISSING  # drag acts this far above the CG (m): current tilts the hull
    fin_yaw_gain: float = MISSING  # tail fins: yaw moment N = gain * max(u_r, 0) * v_r (weathervane), N s^2
    start_jitter: float = MISSING  # start position noise, +- m (x, y, z) around the formation slot
    start_yaw_jitter_deg: float = MISSING


@dataclass
class ThresholdConfig:
    max_lateral: float = MISSING  # |lateral error| above this: lost track
    min_vertical: float = MISSING  # vertical distance above the pipe top outside [min, max]: lost track
    max_vertical: float = MISSING
    success_radius: float = MISSING  # within this distance (m) of its target: success


@dataclass
class RewardConfig:
    """Weights of the `shaped` preset (the letter's r_d, r_t, r_c weights are fixed: 0.1, 0.01, 1)."""

    progress: float = MISSING  # per unit of route progress (0..1) gained in the step
    success: float = MISSING  # once, when the AUV reaches its target
    # once, on collision or lost track (the letter's r_c = -1 comes on top on collision)
    lost: float = MISSING
    lateral: float = MISSING  # potential -lateral * |lateral error| (m): the letter's r_d weight, sideways


@dataclass
class EnvConfig:
    n_agents: int = MISSING
    offsets: list[float] = MISSING  # m, + left of the pipe
    standoff: float = MISSING  # d_TH: vertical distance to the pipe top (m)
    control_dt: float = MISSING
    physics_dt: float = MISSING
    max_steps: int = MISSING
    reward: str = MISSING  # shaped | paper_literal
    reward_weights: RewardConfig = MISSING
    camera: CameraConfig = MISSING
    pipeline: PipelineConfig = MISSING
    auv: AUVConfig = MISSING
    thresholds: ThresholdConfig = MISSING
    box_margin: float = MISSING  # the current field's operating box: route extent plus this margin (m)


def as_env_config(cfg) -> EnvConfig:
    """An EnvConfig dataclass from an EnvConfig, a DictConfig or a plain dict holding every key (what compose
    gives); plain attributes are fast to read in the simulation's hot loop, DictConfig's are not. A typo, a
    wrong type or a missing key raises ConfigError naming it."""
    if isinstance(cfg, EnvConfig):
        return cfg
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    from auv_torchrl.errors import ConfigError

    try:
        merged = OmegaConf.merge(OmegaConf.structured(EnvConfig), cfg)
    except OmegaConfBaseException as exc:
        raise ConfigError(f"invalid env config: {exc}") from None
    missing = sorted(OmegaConf.missing_keys(merged))
    if missing:
        raise ConfigError(
            f"env config: no value for {', '.join(f'env.{k}' for k in missing)} "
            "(compose conf/config.yaml: conf/env/default.yaml holds every value)"
        )
    return OmegaConf.to_object(merged)
