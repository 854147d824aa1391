"""The package list, which pyproject.toml cannot state as one search: auv_torchrl's packages, conf/ (with its
group folders) as auv_torchrl.conf, and auv_torchrl/training/launcher/ as hydra_plugins.auv_torchrl_launcher,
both mapped by pyproject.toml's package-dir."""

from setuptools import find_namespace_packages, setup

CONF = [
    "auv_torchrl.conf",
    *(f"auv_torchrl.conf.{p}" for p in find_namespace_packages(where="conf", exclude=["*__pycache__"])),
]

LAUNCHER = "auv_torchrl.training.launcher"  # installed only under its plugin name
OWN = find_namespace_packages(include=["auv_torchrl*"], exclude=["*.__pycache__", LAUNCHER, f"{LAUNCHER}.*"])

setup(packages=[*OWN, *CONF, "hydra_plugins.auv_torchrl_launcher"])
