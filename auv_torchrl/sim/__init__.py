"""The composer world: N AUVs over a seabed pipeline in a current field (docs/SIM.md)."""

from __future__ import annotations

from auv_torchrl.sim.validate import validate_env_config

ACTIONS = ("up", "down", "left", "right", "front", "back")  # body frame; index = action id


def operating_box(env_cfg):
    """The (x, y, z) box the current field must cover: every route these settings draw, plus margins."""
    from auv_torchrl.sim.route import route_extent

    p = env_cfg.pipeline
    (x0, x1), (y0, y1) = route_extent(p.length, p.n_bends, p.max_bend_deg)
    side = max(abs(o) for o in env_cfg.offsets) + env_cfg.thresholds.max_lateral
    m = float(env_cfg.box_margin) + side
    z1 = p.diameter + env_cfg.thresholds.max_vertical + 2.0
    return ((x0 - m, x1 + m), (y0 - m, y1 + m), (0.0, z1))


def episode_duration(env_cfg) -> float:
    return float(env_cfg.max_steps * env_cfg.control_dt)


def make_composer_env(env_cfg, field, seed=None):
    """dm_control composer Environment of a PipelineTask (auv_torchrl.sim.environment: a leaner substep);
    `seed` seeds its numpy RandomState."""
    from auv_torchrl.sim.config import as_env_config
    from auv_torchrl.sim.environment import Environment
    from auv_torchrl.sim.task import PipelineTask

    env_cfg = as_env_config(env_cfg)
    validate_env_config(env_cfg)
    task = PipelineTask(env_cfg, field)
    return Environment(
        task, random_state=seed, recompile_mjcf_every_episode=False, strip_singleton_obs_buffer_dim=True
    )


__all__ = ["ACTIONS", "make_composer_env", "operating_box", "episode_duration", "validate_env_config"]
