"""Routes: smooth, with bends, seeded; projections give the documented signs."""

import math

import numpy as np
import pytest

from auv_torchrl.sim import operating_box
from auv_torchrl.sim.route import DS, make_route


def _route(seed, **kw):
    args = dict(length=100.0, n_bends=2, min_bend_deg=10.0, max_bend_deg=30.0, bend_radius=15.0) | kw
    return make_route(rng=np.random.default_rng(seed), **args)


def test_route_is_seeded_smooth_and_bends():
    a, b, c = _route(1), _route(1), _route(2)
    np.testing.assert_array_equal(a.points, b.points)
    assert not np.allclose(a.points, c.points)
    assert a.length == pytest.approx(100.0, rel=1e-3)
    dh = np.abs(np.diff(a.heading))
    assert dh.max() <= DS / 15.0 + 1e-9  # curvature never above 1 / bend_radius
    assert np.abs(a.heading).max() >= math.radians(10.0) - 1e-6  # at least one bend of >= 10 degrees
    assert np.allclose(a.points[0], 0.0) and a.heading[0] == 0.0


def test_projection_signs_and_arc_length():
    r = _route(0, n_bends=0)
    s, lat, heading = r.project(np.array([[10.0, 2.0], [40.0, -1.5], [-5.0, 0.5], [110.0, 0.0]]))
    np.testing.assert_allclose(s, [10.0, 40.0, -5.0, 110.0], atol=1e-9)
    np.testing.assert_allclose(lat, [2.0, -1.5, 0.5, 0.0], atol=1e-9)  # + left of the route direction
    np.testing.assert_allclose(heading, 0.0, atol=1e-12)


def test_projection_follows_a_bend():
    r = _route(3, n_bends=1, min_bend_deg=30.0, max_bend_deg=30.0)
    s_q = np.array([20.0, 70.0, 95.0])
    h = r.heading_at(s_q)
    left = np.stack([-np.sin(h), np.cos(h)], -1)
    q = r.point_at(s_q) + 1.25 * left
    s, lat, heading = r.project(q)
    np.testing.assert_allclose(lat, 1.25, atol=0.02)
    np.testing.assert_allclose(s, s_q, atol=0.05)
    np.testing.assert_allclose(heading, h, atol=0.02)


def test_every_route_fits_the_current_box():
    from auv_torchrl.config import compose

    env = compose(["env.pipeline.max_bend_deg=45", "env.pipeline.n_bends=3"]).env
    (x0, x1), (y0, y1), _ = operating_box(env)
    for seed in range(30):
        r = _route(seed, n_bends=3, max_bend_deg=45.0)
        assert (r.points[:, 0] > x0).all() and (r.points[:, 0] < x1).all()
        assert (r.points[:, 1] > y0).all() and (r.points[:, 1] < y1).all()


def _project_numpy(r, xy):
    """The closest-point rule in numpy vector algebra (all segments at once, ends extended)."""
    rel = xy[:, None, :] - r.points[None, :-1, :]
    t = np.einsum("ksd,sd->ks", rel, r.seg_dir)
    lo, hi = np.zeros(t.shape[1]), r.seg_len.copy()
    lo[0], hi[-1] = -np.inf, np.inf
    tc = np.clip(t, lo, hi)
    d = rel - tc[..., None] * r.seg_dir[None]
    j = np.argmin(np.einsum("ksd,ksd->ks", d, d), axis=1)
    k = np.arange(len(xy))
    dj, rj = r.seg_dir[j], rel[k, j]
    return r.s[j] + tc[k, j], dj[:, 0] * rj[:, 1] - dj[:, 1] * rj[:, 0], np.arctan2(dj[:, 1], dj[:, 0])


@pytest.mark.parametrize("seed", range(6))
def test_compiled_projection_equals_the_numpy_form(seed):
    """Route.project (compiled) against the vectorised numpy form: near the pipe, far from it, before the start
    and past the end, on bends."""
    r = _route(seed, n_bends=3, min_bend_deg=20.0, max_bend_deg=60.0)
    rng = np.random.default_rng(seed)
    near = r.points[rng.integers(0, len(r.points), 40)] + rng.normal(0.0, 3.0, (40, 2))
    far = np.column_stack([rng.uniform(-40, 140, 40), rng.uniform(-80, 80, 40)])
    for xy in (near, far, np.array([[-7.0, 1.0], [r.points[-1, 0] + 9.0, r.points[-1, 1]]])):
        for got, want in zip(r.project(xy), _project_numpy(r, xy), strict=True):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
