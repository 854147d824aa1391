"""The Hydra configs, packaged as auv_torchrl.conf (pyproject.toml's package-dir); YAML only."""
