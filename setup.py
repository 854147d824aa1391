"""The package list, which pyproject.toml cannot state as one search: auv_torchrl's packages, and conf/ (with
its group folders) as auv_torchrl.conf, mapped by pyproject.toml's package-dir."""

from setuptools import find_namespace_packages, setup

CONF = [
    "auv_torchrl.conf",
    *(f"auv_torchrl.conf.{p}" for p in find_namespace_packages(where="conf", exclude=["*__pycache__"])),
]

setup(packages=[*find_namespace_packages(include=["auv_torchrl*"], exclude=["*.__pycache__"]), *CONF])
