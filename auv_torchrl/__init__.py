"""auv-torchrl: three AUVs follow a seabed pipeline in ROMS ocean currents, one discrete-SAC agent each.

`auv_torchrl.make_env` is `auv_torchrl.envs.make_env`, e.g. `make_env(["current.intensity=0.5"])`; it is
imported on first use, so that `import auv_torchrl` stays light.
"""

__version__ = "0.1.0"


def __getattr__(name: str):
    if name == "make_env":
        from auv_torchrl.envs import make_env

        return make_env
    raise AttributeError(f"module 'auv_torchrl' has no attribute {name!r}")


__all__ = ["make_env", "__version__"]
