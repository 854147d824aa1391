"""Hydrodynamics on the real composer task: drift with the current, cruise speed, bounded attitude."""

import numpy as np
import pytest
from sim_tools import WIDE, hold, velocities


@pytest.mark.parametrize("intensity,direction", [(0.5, 90.0), (1.0, 45.0), (0.75, 0.0)])
def test_unpowered_auv_drifts_with_the_current(make, intensity, direction):
    env, _ = make(
        [
            "current=uniform",
            f"current.intensity={intensity}",
            f"current.direction_deg={direction}",
            "env.pipeline.length=300",
            *WIDE,
        ]
    )
    env.reset()
    ts = hold(env, -1, 60)  # coast 30 s
    v = velocities(env)
    c = ts.observation["current"]
    assert np.linalg.norm(c, axis=1) == pytest.approx(intensity, rel=1e-6)
    err = np.linalg.norm(v - c, axis=1) / np.linalg.norm(c, axis=1)
    assert (err < 0.05).all(), err
    assert not env.task.status()["terminated"].any()


@pytest.mark.parametrize("cruise", [2.0, 1.25])
def test_front_in_still_water_reaches_cruise_speed(make, cruise):
    env, cfg = make(["current=none", f"env.auv.cruise_speed={cruise}", *WIDE, "env.pipeline.length=300"])
    env.reset()
    hold(env, 4, 40)  # 20 s
    speed = np.linalg.norm(velocities(env), axis=1)
    assert speed == pytest.approx(np.full(cfg.env.n_agents, cruise), rel=0.02)


@pytest.mark.parametrize("action,axis,key", [(2, 1, "sway_speed"), (0, 2, "heave_speed")])
def test_sway_and_heave_reach_their_speeds(make, action, axis, key):
    env, cfg = make(["current=none", *WIDE])
    env.reset()
    hold(env, action, 20)
    v = velocities(env)
    speed = np.linalg.norm(v, axis=1)
    assert speed == pytest.approx(np.full(3, getattr(cfg.env.auv, key)), rel=0.03)


def test_attitude_moves_under_current_but_stays_bounded(make):
    env, _ = make(["current=uniform", "current.intensity=1.0", "current.direction_deg=90", *WIDE])
    env.reset()
    rolls = []
    for k in range(60):
        ts = env.step(np.full(3, 3 if k % 3 else 4))  # push right against a northward current
        rolls.append(ts.observation["pose"][:, :2].copy())
    rp = np.abs(np.array(rolls))
    assert rp[..., 0].max() > np.radians(0.5)  # the hull heels
    assert rp.max() < np.radians(20.0)  # and rights itself


def test_done_auv_stays_put(make):
    env, _ = make(["current=uniform", "current.intensity=0.5", "current.direction_deg=90"])
    env.reset()
    action = np.array([1, 4, 4])  # AUV 0 dives until it loses the pipe (vertical < min)
    for _ in range(40):
        ts = env.step(action)
        if env.task.status()["terminated"][0]:
            break
    st = env.task.status()
    assert st["terminated"][0] and st["lost"][0] and not st["collision"][0]
    frozen = ts.observation["position"][0].copy()
    for _ in range(5):
        ts = env.step(action)
        st = env.task.status()
        if st["terminated"].all():
            break
        assert not st["alive"][0]
        assert ts.reward[0] == 0.0
        np.testing.assert_array_equal(ts.observation["position"][0], frozen)
        np.testing.assert_allclose(env.physics.data.qpos[env.task._bound[2][0]][:3], frozen, atol=1e-9)


def test_front_holds_heading_and_a_sway_step_steers_that_way(make):
    env, _ = make(["current=uniform", "current.intensity=0.75", "current.direction_deg=120", *WIDE])
    env.reset()
    y0 = hold(env, 4, 6).observation["pose"][:, 2].copy()
    y1 = hold(env, 4, 6).observation["pose"][:, 2].copy()
    np.testing.assert_allclose(y1, y0, atol=np.radians(1.0))  # weathervane sees only v - c: heading kept
    env.step(np.array([2, 3, 4]))  # left, right, front
    y2 = hold(env, 4, 4).observation["pose"][:, 2]
    d = np.degrees(y2 - y1)
    assert d[0] > 5.0 and d[1] < -5.0 and abs(d[2]) < 1.0, d


def test_wrench_follows_the_documented_model():
    """The substep wrench against the model of hydro.py's docstring, written with numpy vector algebra."""
    from scipy.spatial.transform import Rotation

    from auv_torchrl.config import compose
    from auv_torchrl.sim.hydro import ACTION_AXES, Hydrodynamics

    c = compose([]).env.auv
    hydro = Hydrodynamics(c)
    lin, quad = np.array(c.linear_damping), np.array(c.quadratic_damping)
    alin, aquad = np.array(c.angular_linear_damping), np.array(c.angular_quadratic_damping)
    speeds = np.array([c.cruise_speed, c.sway_speed, c.heave_speed])
    rng = np.random.default_rng(0)
    for trial in range(20):
        n = 1 + trial % 4
        R = Rotation.random(n, random_state=trial).as_matrix()
        v, w, cur = rng.normal(size=(3, n, 3))
        action = rng.integers(-1, 6, size=n)
        out = hydro.wrench(R, v, w, cur, action)
        assert out.shape == (n, 6)
        for i in range(n):
            vr = R[i].T @ (v[i] - cur[i])
            drag = -(lin + quad * np.abs(vr)) * vr
            axis = ACTION_AXES[action[i]]  # row 6 (action -1): no thrust
            thrust = axis * (lin * speeds + quad * speeds**2)
            torque = -(alin + aquad * np.abs(w[i])) * w[i]
            torque[2] += c.fin_yaw_gain * max(vr[0], 0.0) * vr[1]
            zb = R[i][:, 2]
            g_bg = c.mass * 9.81 * c.metacentric_height
            moment = (
                R[i] @ torque
                + g_bg * np.cross(zb, [0.0, 0.0, 1.0])
                + np.cross(c.pressure_centre_height * zb, R[i] @ drag)
            )
            np.testing.assert_allclose(out[i, :3], R[i] @ (drag + thrust), rtol=1e-12, atol=1e-9)
            np.testing.assert_allclose(out[i, 3:], moment, rtol=1e-12, atol=1e-9)
