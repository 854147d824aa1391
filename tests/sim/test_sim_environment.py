"""auv_torchrl.sim.environment: the lean substep gives composer's own states and PhysicsErrors."""

import numpy as np
import pytest
from dm_control import composer
from dm_control.rl import control

from auv_torchrl.sim.environment import Environment

SETTINGS = ["current=roms", "current.intensity=1.0", "env.offsets=[-1.0,0.0,3.0]", "env.max_steps=40"]


def _state(env):
    d = env.physics.data
    return [d.time, d.qpos.copy(), d.qvel.copy(), d.qacc.copy(), d.xfrc_applied.copy(), d.sensordata.copy()]


def test_lean_substep_is_composers_bit_for_bit(make):
    lean, _ = make(SETTINGS, seed=4)
    stock, _ = make(SETTINGS, seed=4)
    stock.__class__ = composer.Environment  # the same env stepped by composer's own substep
    assert type(lean) is Environment
    rng = np.random.default_rng(0)
    # AUVs 0 and 1 meet in some episodes (left / right), so contacts and collisions are stepped too
    acts = np.where(rng.random((400, 3)) < 0.4, [2, 3, 4], rng.integers(0, 6, size=(400, 3)))
    collided = episodes = 0
    for env in (lean, stock):
        env.reset()
    for a in acts:
        ts_l, ts_s = lean.step(a), stock.step(a)
        for x, y in zip(_state(lean), _state(stock), strict=True):
            np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(ts_l.reward, ts_s.reward)
        np.testing.assert_array_equal(ts_l.observation["pixels"], ts_s.observation["pixels"])
        collided += int(lean.task.status()["collision"].any())
        if ts_l.last():
            assert ts_s.last()
            episodes += 1
            lean.reset(), stock.reset()
    assert lean._lean_ok  # the lean path ran
    assert collided and episodes >= 5


@pytest.mark.parametrize("cls", [Environment, composer.Environment], ids=["lean", "composer"])
def test_a_divergent_state_raises_physics_error(make, cls):
    env, _ = make(SETTINGS)
    env.__class__ = cls
    env.reset()
    env.step(np.full(3, 4))
    env.physics.data.qvel[:] = 1e12  # MuJoCo warns (bad qacc) and resets its data
    with pytest.raises(control.PhysicsError, match="Physics state is invalid"):
        env.step(np.full(3, 4))
