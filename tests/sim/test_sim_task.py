"""PipelineTask semantics on the real composer env: signs, termination, rewards, routes per episode."""

import numpy as np
import pytest
from sim_tools import WIDE, hold

from auv_torchrl.sim.reward import letter_terms


def test_status_signs_follow_the_moves(make):
    env, cfg = make(["current=none", *WIDE])
    env.reset()
    s0 = env.task.status()
    assert set(s0) >= {
        "terminated",
        "truncated",
        "success",
        "collision",
        "vertical_error",
        "lateral_error",
        "progress",
        "pipe_in_view",
        "path_heading",
        "alive",
    }
    assert s0["alive"].all() and not s0["terminated"].any()
    assert np.abs(s0["lateral_error"]).max() <= cfg.env.auv.start_jitter + 1e-9
    assert s0["pipe_in_view"].all()  # on track, the pipe is in every camera
    hold(env, 2, 4)  # left
    s1 = env.task.status()
    assert (s1["lateral_error"] > s0["lateral_error"] + 1.0).all()
    hold(env, 0, 3)  # up
    s2 = env.task.status()
    assert (s2["vertical_error"] > s1["vertical_error"] + 0.5).all()
    hold(env, 4, 6)  # front
    s3 = env.task.status()
    assert (s3["progress"] > s2["progress"] + 0.015).all()
    hold(env, 2, 8)  # far off to the left: AUV 2 (track 3 m left of the pipe) loses sight of it
    s4 = env.task.status()
    assert s4["lateral_error"][2] > 8.0 and not s4["pipe_in_view"][2]


def test_success_at_the_target_ends_the_episode(make):
    env, cfg = make(["current=none", "env.pipeline.length=20", "env.pipeline.n_bends=0"])
    env.reset()
    for _ in range(60):
        ts = env.step(np.full(3, 4))
        if ts.last():
            break
    st = env.task.status()
    assert ts.last() and st["success"].all() and st["terminated"].all() and not st["collision"].any()
    assert (st["progress"] > 0.8).all()


def test_time_out_truncates_every_running_auv(make):
    env, _ = make(["current=none", "env.max_steps=5"])
    env.reset()
    ts = hold(env, 4, 5)
    st = env.task.status()
    assert ts.last() and st["truncated"].all() and not st["terminated"].any()


def test_auvs_that_meet_collide(make):
    env, _ = make(["current=none", "env.offsets=[-1.0,0.0,3.0]"])
    env.reset()
    for _ in range(10):
        env.step(np.array([2, 3, 4]))  # AUV 0 moves left, AUV 1 right: they meet
        if env.task.status()["collision"][:2].all():
            break
    st = env.task.status()
    assert st["collision"][:2].all() and st["terminated"][:2].all() and not st["collision"][2]


def test_paper_literal_reward_is_constant_zero(make):
    env, _ = make(
        ["current=uniform", "current.intensity=0.5", "env.reward=paper_literal", "env.offsets=[-1.0,0.0,1.0]"]
    )
    rng = np.random.default_rng(0)
    seen = []
    for _ in range(2):
        ts = env.reset()
        while not ts.last():
            ts = env.step(rng.integers(0, 6, size=3))
            seen.append(ts.reward.copy())
    seen = np.array(seen)
    assert len(seen) > 10 and (seen == 0.0).all()


def test_shaped_return_telescopes(make):
    """Over any episode the shaped return is phi_T - phi_0 + w_p (p_T - p_0) + bonuses: bounded shaping."""
    env, cfg = make(["current=uniform", "current.intensity=0.25", "env.max_steps=60"])
    w = cfg.env.reward_weights
    rng = np.random.default_rng(1)
    env.reset()
    s0 = env.task.status()
    total = np.zeros(3)
    ts = env.reset()
    s0 = env.task.status()
    while not ts.last():
        ts = env.step(np.where(rng.random(3) < 0.6, 4, rng.integers(0, 6, size=3)))
        total += ts.reward
    sT = env.task.status()

    def phi(s):
        r_d, r_t, _ = letter_terms(s["vertical_error"], s["distance_to_target"], s["collision"])
        return np.clip(r_d + r_t, -1, 1) - w.lateral * np.abs(s["lateral_error"])

    expect = (
        phi(sT)
        - phi(s0)
        + w.progress * (sT["route_fraction"] - s0["route_fraction"])
        + w.success * sT["success"]
        + (w.lost * (sT["collision"] | sT["lost"]) - sT["collision"])
    )
    np.testing.assert_allclose(total, expect, atol=1e-9)
    assert np.abs(phi(sT) - phi(s0)).max() <= 2.0 + w.lateral * cfg.env.thresholds.max_lateral


def test_backing_away_from_the_start_costs_progress(make):
    """Behind the start `progress` stays 0 but the shaped reward's route fraction goes negative: holding "back"
    from the start earns -w_progress per route length backed, not 0 (a trained agent exploited the 0)."""
    env, cfg = make(["current=none", "env.max_steps=40"])
    ts = env.reset()
    total = np.zeros(3)
    for _ in range(30):
        ts = env.step(np.full(3, 5))  # back
        total += ts.reward
        if ts.last():
            break
    st = env.task.status()
    assert (st["progress"] == 0).all() and (st["route_fraction"] < -0.05).all()
    assert (total < -0.5).all(), total


def test_route_per_episode_or_fixed(make):
    env, _ = make(["current=none"])
    env.reset()
    a = env.task.route.points.copy()
    env.reset()
    assert not np.allclose(a, env.task.route.points)
    env2, _ = make(["current=none", "env.pipeline.route_seed=7"])
    env2.reset()
    b = env2.task.route.points.copy()
    env2.reset()
    np.testing.assert_array_equal(b, env2.task.route.points)
    # the pipe's capsules follow the route
    seg = env2.physics.bind(env2.task.pipeline.segments).xpos
    _, lat, _ = env2.task.route.project(seg[:, :2])
    assert np.abs(lat).max() < 0.05


def test_same_seed_same_episode(make):
    def run(seed):
        env, _ = make(["current=uniform", "current.intensity=0.5"], seed=seed)
        rng = np.random.default_rng(5)
        out = [env.reset().observation["position"].copy()]
        for _ in range(15):
            ts = env.step(rng.integers(0, 6, size=3))
            out.append(
                np.concatenate([ts.observation["position"], ts.observation["pixels"].reshape(3, -1)], 1)
            )
        return out

    a, b, c = run(3), run(3), run(4)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(a[0], c[0])


@pytest.mark.parametrize("bad", [7, -2])
def test_out_of_range_action_is_refused(make, bad):
    env, _ = make(["current=none"])
    env.reset()
    with pytest.raises(ValueError, match="0..5"):
        env.step(np.array([0, bad, 0]))


def test_observation_is_the_state_after_the_step(make):
    """Each observable is read once per control step, after its last substep (not at the other substeps)."""
    env, _ = make(["current=uniform", "current.intensity=0.5"])
    env.reset()
    task = env.task
    reads, observe = [], task._observation
    task._observation = lambda physics, key: reads.append(key) or observe(physics, key)
    for a in ([4, 4, 4], [2, 0, 5], [3, 1, 4]):
        reads.clear()
        ts = env.step(np.array(a))
        assert sorted(reads) == ["current", "pixels", "pose", "position"]
        q = env.physics.data.qpos[task._bound[2]]
        np.testing.assert_array_equal(ts.observation["position"], q[:, :3])
        cur = task.field.velocity(env.physics.data.time, q[:, :3])
        np.testing.assert_array_equal(ts.observation["current"], cur)


def _in_view_numpy(points, z_top, cpos, cmat, tan_half, view_range):
    p3 = np.column_stack([points[::2], np.full(len(points[::2]), z_top)])
    rel = p3[None] - cpos[:, None]
    loc = np.einsum("npj,nji->npi", rel, cmat.reshape(-1, 3, 3))
    depth = -loc[..., 2]
    inside = (depth > 0) & (np.abs(loc[..., :2]) <= (depth * tan_half)[..., None]).all(-1)
    return (inside & ((rel**2).sum(-1) <= view_range**2)).any(1)


def test_pipe_in_view_is_the_frustum_rule(make):
    """pipe_in_view (compiled) against the rule written in numpy: some pipe-top point, every 1 m, in front of
    the camera, inside its square field of view and within view_range. In the task's states (view_range short
    here, so that it binds; along the track and turned away), then from random camera poses."""
    from scipy.spatial.transform import Rotation

    from auv_torchrl.sim.camera.render import _in_view

    env, cfg = make(["current=uniform", "current.intensity=0.3", "env.camera.view_range=3.5", *WIDE])
    env.reset()
    task, seen = env.task, set()
    tan_half, vr = np.tan(np.radians(cfg.env.camera.fovy) / 2), cfg.env.camera.view_range
    ids = [env.physics.model.name2id(n, "camera") for n in task.camera_names]
    for a in [[4, 4, 4]] * 6 + [[2, 3, 0]] * 12 + [[5, 2, 1]] * 12:
        env.step(np.array(a))
        data = env.physics.data
        want = _in_view_numpy(
            task.route.points, task.pipe_top, data.cam_xpos[ids], data.cam_xmat[ids], tan_half, vr
        )
        live = task.status()["alive"]
        np.testing.assert_array_equal(task.status()["pipe_in_view"][live], want[live])
        seen.update(want[live].tolist())
    assert seen == {True, False}  # both verdicts were checked
    rng, pts, counts = np.random.default_rng(0), task.route.points, np.zeros(2, int)
    for trial in range(200):
        cpos = np.column_stack(
            [pts[rng.integers(0, len(pts), 3)] + rng.normal(0, 3, (3, 2)), rng.uniform(0, 6, 3)]
        )
        cmat = np.ascontiguousarray(Rotation.random(3, random_state=trial).as_matrix().reshape(3, 9))
        got = np.empty(3, dtype=bool)
        _in_view(pts, task.pipe_top, cpos, cmat, tan_half, 8.0**2, got)
        want = _in_view_numpy(pts, task.pipe_top, cpos, cmat, tan_half, 8.0)
        np.testing.assert_array_equal(got, want)
        counts += np.bincount(want.astype(int), minlength=2)
    assert counts.min() > 50  # both verdicts, often


def test_status_view_is_the_status_without_copies(make):
    env, _ = make(["current=uniform", "current.intensity=0.5"])
    env.reset()
    for a in ([4, 4, 4], [2, 0, 5]):
        env.step(np.array(a))
        view, copy = env.task.status_view(), env.task.status()
        assert list(view) == list(copy)
        for k, v in copy.items():
            np.testing.assert_array_equal(view[k], v)
            assert view[k] is env.task.status_view()[k] and view[k] is not v  # the task's own arrays
        with pytest.raises(TypeError):
            view["success"] = v  # a read-only mapping
    before = {k: v.copy() for k, v in view.items()}
    env.step(np.array([3, 1, 4]))
    for k, v in before.items():  # the next step writes new arrays, the old ones keep their values
        np.testing.assert_array_equal(view[k], v)


def test_render_cameras_gives_the_observed_pixels_and_the_overview_a_picture(make):
    env, _ = make(["current=uniform", "current.intensity=0.5"])
    env.reset()
    ts = env.step(np.array([4, 2, 4]))
    seen = ts.observation["pixels"].copy()
    got = env.task.render_cameras(env.physics)
    np.testing.assert_array_equal(got, seen)
    out = np.zeros_like(seen)
    assert env.task.render_cameras(env.physics, out, np.array([False, True, False])) is out
    assert not out[[0, 2]].any()
    np.testing.assert_array_equal(out[1], seen[1])
    np.testing.assert_array_equal(ts.observation["pixels"], seen)  # the observation is left alone
    img = env.task.render_overview(env.physics, 60, 80)
    assert img.shape == (60, 80, 3) and img.dtype == np.uint8 and img.std() > 5
