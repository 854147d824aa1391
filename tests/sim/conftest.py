"""Fixture `make`: real composer envs, closed after the test."""

import pytest
from sim_tools import build


@pytest.fixture
def make():
    envs = []

    def _make(overrides=(), seed=0):
        env, cfg = build(overrides, seed)
        envs.append(env)
        return env, cfg

    yield _make
    for env in envs:
        env.task.close()
        env.close()
