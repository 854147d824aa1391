"""auv-torchrl: three AUVs follow a seabed pipeline in ROMS ocean currents, one discrete-SAC agent each."""

__version__ = "0.1.0"


def make_env(overrides=(), **kwargs):
    """Compose the Hydra config with `overrides` (e.g. ["current.intensity=0.5"]) and build the TorchRL env."""
    from auv_torchrl.envs import make_env as _make_env

    return _make_env(overrides, **kwargs)


__all__ = ["make_env", "__version__"]
