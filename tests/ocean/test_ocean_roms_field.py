"""kind=roms: the sim-frame mapping, the intensity contract and episode windows on real ROMS data."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_torchrl.config import compose
from auv_torchrl.errors import ConfigError
from auv_torchrl.ocean import DEFAULT_ROMS_FILE, make_current_field
from auv_torchrl.ocean.grid import EARTH_RADIUS_M
from auv_torchrl.ocean.reader import RomsData

BOX = ((-29.0, 129.0), (-60.0, 60.0), (0.0, 8.5))
DURATION = 150.0


@pytest.fixture(scope="module")
def default_cfg():
    return compose([]).current


def mapped(cfg, x, y):
    """The documented mapping: anchor + spatial_scale * (x, y) metres east/north (local tangent plane)."""
    lat0 = cfg.anchor_lat
    lon = cfg.anchor_lon + cfg.spatial_scale * x / (
        EARTH_RADIUS_M * math.cos(math.radians(lat0)) * math.pi / 180
    )
    lat = lat0 + cfg.spatial_scale * y / (EARTH_RADIUS_M * math.pi / 180)
    return lon, lat


def test_default_config_uses_the_packaged_file(default_cfg):
    assert default_cfg.kind == "roms" and default_cfg.path is None
    f = make_current_field(default_cfg, BOX, DURATION)
    assert f.data.paths == [DEFAULT_ROMS_FILE]
    v = f.velocity(0.0, np.array([[0.0, 0.0, 2.0], [100.0, 20.0, 4.0], [50.0, -30.0, 1.0]]))
    assert v.shape == (3, 3) and v.dtype == np.float64 and np.isfinite(v).all()


def test_velocity_follows_the_mapping(default_cfg):
    """field.velocity(t, (x, y, z)) / scale equals the reader at the mapped lon/lat, at height z above the
    local seabed, at ROMS time t0 + time_scale * t (up to the resampling's interpolation error)."""
    cfg = compose(["current.intensity=null"]).current
    f = make_current_field(cfg, BOX, DURATION)
    f.start_episode(np.random.default_rng(11))
    assert f.scale == 1.0
    r = RomsData(DEFAULT_ROMS_FILE)
    rng = np.random.default_rng(0)
    pts = np.column_stack([rng.uniform(-29, 129, 40), rng.uniform(-60, 60, 40), rng.uniform(0.2, 8.5, 40)])
    ref_speed = 0.0
    for t in (0.0, 37.3, 150.0):
        got = f.velocity(t, pts)
        lon, lat = mapped(cfg, pts[:, 0], pts[:, 1])
        want = r.sample(f.t0 + cfg.time_scale * t, lon, lat, hab=pts[:, 2])
        ref_speed = max(ref_speed, np.abs(want[:, :2]).max())
        np.testing.assert_allclose(got[:, :2], want[:, :2], atol=0.03 * ref_speed)
        np.testing.assert_allclose(got[:, 2], want[:, 2], atol=0.03 * np.abs(want[:, 2]).max() + 1e-6)
    assert ref_speed > 0.01


@settings(max_examples=10, deadline=None)
@given(lo=st.floats(0.0, 1.0), width=st.floats(0.0, 1.0), seed=st.integers(0, 2**32 - 1))
def test_intensity_equals_strength_each_episode(lo, width, seed):
    """Domain randomisation: the drawn intensity lies in the range and the episode's strength (mean
    horizontal speed over box and window, docs/OCEAN.md) equals it; an independent Monte-Carlo agrees."""
    f = make_current_field({"kind": "roms", "intensity_range": [lo, lo + width]}, BOX, DURATION)
    f.start_episode(np.random.default_rng(seed))
    assert lo <= f.intensity <= lo + width
    assert f.strength() == pytest.approx(f.intensity, rel=1e-9, abs=1e-12)
    rng = np.random.default_rng(seed + 1)
    lo_b, hi_b = np.array([b[0] for b in BOX]), np.array([b[1] for b in BOX])
    nt = 60
    mc = np.mean(
        [
            np.hypot(*f.velocity(t, lo_b + (hi_b - lo_b) * rng.random((300, 3)))[:, :2].T).mean()
            for t in (np.arange(nt) + rng.random(nt)) / nt * DURATION
        ]
    )
    assert mc == pytest.approx(f.intensity, rel=0.05, abs=1e-9)


def test_episode_draws_are_deterministic_and_vary(default_cfg):
    f = make_current_field(default_cfg, BOX, DURATION)
    g = make_current_field(default_cfg, BOX, DURATION)
    p = np.array([[10.0, 0.0, 2.0]] * 3)
    f.start_episode(np.random.default_rng(5))
    g.start_episode(np.random.default_rng(5))
    assert f.t0 == g.t0
    np.testing.assert_array_equal(f.velocity(20.0, p), g.velocity(20.0, p))
    t0s = set()
    for s in range(6):
        f.start_episode(np.random.default_rng(s))
        lo, hi = f.data.span
        assert lo <= f.t0 <= hi - f.time_scale * DURATION
        t0s.add(f.t0)
    assert len(t0s) == 6


def test_start_time_fixes_the_window():
    f = make_current_field({"kind": "roms", "start_time": 7200.0}, BOX, DURATION)
    for s in range(3):
        f.start_episode(np.random.default_rng(s))
        assert f.t0 == 7200.0


def test_seabed_is_no_slip_with_the_log_law(default_cfg):
    f = make_current_field(default_cfg, BOX, DURATION)
    v = f.velocity(5.0, np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.005], [0.0, 0.0, 1.0]]))
    assert not v[:2, :2].any() and np.hypot(*v[2, :2]) > 0
    c = make_current_field({"kind": "roms", "bottom": "constant"}, BOX, DURATION)
    assert np.hypot(*c.velocity(5.0, np.array([[0.0, 0.0, 0.0]]))[0, :2]) > 0


@pytest.mark.parametrize(
    "cfg, match",
    [
        ({"kind": "roms", "time_scale": 5000.0}, "lower current.time_scale"),
        ({"kind": "roms", "start_time": -50.0}, "start_time"),
        ({"kind": "roms", "anchor_lon": 130.0}, "anchor"),
        ({"kind": "roms", "spatial_scale": 2000.0}, "leaves the ROMS grid"),
        ({"kind": "roms", "bottom": "sand"}, "current.bottom"),
        ({"kind": "roms", "depth_reference": "moon"}, "current.depth_reference"),
        ({"kind": "roms", "direction_deg": 90.0}, "direction_deg=90.0 applies to kind=uniform and tidal"),
    ],
)
def test_bad_roms_configs(cfg, match):
    with pytest.raises(ConfigError, match=match):
        make_current_field(cfg, BOX, DURATION)


def test_real_norfjords_files_as_current(roms_files):
    """The real (rotated, packed, land-filled) files drive a field too: a 2 h 40 min window over a 4 h
    span; periodic time allows a window longer than the data."""
    cfg = {
        "kind": "roms",
        "path": [str(p) for p in roms_files],
        "anchor_lon": 5.672,
        "anchor_lat": 59.03,
        "spatial_scale": 2.0,
        "time_scale": 64.0,
        "intensity": 0.3,
    }
    box = ((-50.0, 50.0), (-50.0, 50.0), (0.0, 5.0))
    f = make_current_field(cfg, box, DURATION)
    f.start_episode(np.random.default_rng(1))
    assert f.strength() == pytest.approx(0.3)
    with pytest.raises(ConfigError, match="time_scale"):
        make_current_field({**cfg, "time_scale": 200.0}, box, DURATION)
    g = make_current_field({**cfg, "time_scale": 200.0, "time_outside": "periodic"}, box, DURATION)
    g.start_episode(np.random.default_rng(2))
    assert np.isfinite(g.velocity(149.0, np.zeros((3, 3)) + [0, 0, 1.0])).all()


def test_depth_reference_anchor_uses_the_anchor_depth():
    """depth_reference=anchor: a point is at depth h(anchor) - z everywhere, so where the local seabed is
    clearly shallower it is in rock (still water), and where it is clearly deeper it sees flowing water."""
    from auv_torchrl.ocean.grid import bilinear

    cfg = compose(
        ["current.intensity=null", "current.depth_reference=anchor", "current.spatial_scale=400"]
    ).current
    anc = make_current_field(cfg, BOX, DURATION)
    anc.start_episode(np.random.default_rng(3))
    r = RomsData(DEFAULT_ROMS_FILE)
    rng = np.random.default_rng(4)
    pts = np.column_stack([rng.uniform(-29, 129, 400), rng.uniform(-60, 60, 400), rng.uniform(0.5, 8.0, 400)])
    lon, lat = mapped(cfg, pts[:, 0], pts[:, 1])
    h_local = bilinear(r.h, *r.locate(lon, lat, strict_land=False))
    speed = np.hypot(*anc.velocity(0.0, pts)[:, :2].T)
    rock = h_local < anc.h_anchor - pts[:, 2] - 150.0
    water = h_local > anc.h_anchor + 150.0
    assert rock.sum() > 10 and water.sum() > 10
    assert np.median(speed[rock]) == 0.0 and np.all(speed[water] > 0.0)
    assert speed[rock].mean() < 0.1 * speed[water].mean()  # the node grid blurs the rock edge a little


def test_intensity_range_from_hydra_override():
    """Issue 4's sweep override: current.intensity_range=[0.0,1.0] draws per episode on the default field."""
    cfg = compose(["current.intensity_range=[0.0,1.0]"]).current
    f = make_current_field(cfg, BOX, DURATION)
    drawn = []
    for s in range(4):
        f.start_episode(np.random.default_rng(s))
        drawn.append(f.intensity)
        assert f.strength() == pytest.approx(f.intensity, rel=1e-9)
    assert all(0.0 <= d <= 1.0 for d in drawn) and len(set(drawn)) == 4


def test_field_pickles_for_worker_processes(default_cfg):
    import pickle

    f = make_current_field(default_cfg, BOX, DURATION)
    f.start_episode(np.random.default_rng(8))
    g = pickle.loads(pickle.dumps(f))
    p = np.array([[3.0, 4.0, 2.0]] * 3)
    np.testing.assert_array_equal(f.velocity(12.0, p), g.velocity(12.0, p))
    g.start_episode(np.random.default_rng(9))  # reads the data again through reopened files
    f.start_episode(np.random.default_rng(9))
    np.testing.assert_array_equal(f.velocity(12.0, p), g.velocity(12.0, p))
    assert f.velocity(1.0, np.zeros((0, 3))).shape == (0, 3)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), t=st.floats(-5.0, 160.0))
def test_few_point_and_many_point_paths_agree(seed, t):
    """The simulator's 3-point path (compiled, trilinear coefficients) and the vectorised path (> 16
    points) interpolate the same node grid, including points outside the box (clamped) and on its edges."""
    f = make_current_field({"kind": "roms", "intensity": 0.8, "turbulence": 0.0}, BOX, DURATION)
    rng = np.random.default_rng(seed)
    pts = np.column_stack([rng.uniform(-60, 160, 20), rng.uniform(-90, 90, 20), rng.uniform(-1.0, 12.0, 20)])
    pts[0] = [BOX[0][1] + 1e3, BOX[1][1] + 1e3, 1e3]  # far outside: the last node on every axis
    many = f.velocity(t, np.concatenate([pts, pts]))[:20]
    few = np.concatenate([f.velocity(t, pts[k : k + 3]) for k in range(0, 18, 3)] + [f.velocity(t, pts[18:])])
    np.testing.assert_allclose(few, many, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("kept", [3, 128])
def test_kept_snapshot_samples_give_the_same_episodes(monkeypatch, kept):
    """Episodes of a field that has run many others (its node-grid samples kept, some evicted) equal a fresh
    field's, bit for bit."""
    from auv_torchrl.ocean import roms_field

    monkeypatch.setattr(roms_field, "SAMPLES_KEPT", kept)
    cfg = {"kind": "roms", "intensity": 0.7, "turbulence": 0.0}
    used = make_current_field(cfg, BOX, DURATION)
    pts = np.array([[0.0, 0.0, 2.0], [60.0, 20.0, 4.0], [120.0, -30.0, 1.0]])
    for seed in range(12):
        used.start_episode(np.random.default_rng(seed))
    assert 0 < len(used._samples) <= kept
    for seed in (3, 11, 40):
        fresh = make_current_field(cfg, BOX, DURATION)
        fresh.start_episode(np.random.default_rng(seed))
        used.start_episode(np.random.default_rng(seed))
        assert used.scale == fresh.scale
        for t in (0.0, 33.3, 149.0):
            np.testing.assert_array_equal(used.velocity(t, pts), fresh.velocity(t, pts))


def test_strength_quadrature_equals_queries_one_time_at_a_time():
    """The quadrature's batched path (corner values gathered once per knot) gives each (time, point) exactly
    what a query at that time gives, and strength() is their mean horizontal speed."""
    from auv_torchrl.ocean.field import strength_points, strength_times

    f = make_current_field({"kind": "roms", "intensity": 0.6, "turbulence": 0.0}, BOX, DURATION)
    f.start_episode(np.random.default_rng(4))
    times, pts = strength_times(DURATION), strength_points(BOX)
    batched = f._native_at_times(times, pts)
    one_by_one = np.stack([f.velocity(float(t), pts) / f.scale for t in times])
    np.testing.assert_allclose(batched, one_by_one, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(batched[5], f._interp_many(*f._time(float(times[5])), pts))
    # bit for bit the numpy form the compiled pass replaced: corner values interpolated in time, then einsum
    for t in times[::7]:
        k, ft = f._time(float(t))
        w, idx = f._corners(pts)
        v = (1.0 - ft) * f._grid[idx + k * f._tstride] + ft * f._grid[idx + (k + 1) * f._tstride]
        np.testing.assert_array_equal(f._interp_many(k, ft, pts), np.einsum("nc,ncd->nd", w, v))
    assert f.strength() == pytest.approx(0.6, rel=1e-12)


def _numpy_pairs(g):
    """The per-cell coefficient pairs written with numpy slices (the form the compiled kernel replaced)."""
    p = np.concatenate([g, g[:, :, :, -1:]], axis=3)
    p = np.concatenate([p, p[:, :, -1:]], axis=2)
    p = np.concatenate([p, p[:, -1:]], axis=1)
    nz, ny, nx = g.shape[1:4]

    def v(di, dj, dm):
        return p[:, dm : dm + nz, dj : dj + ny, di : di + nx]

    f000, f100, f010, f110 = v(0, 0, 0), v(1, 0, 0), v(0, 1, 0), v(1, 1, 0)
    f001, f101, f011, f111 = v(0, 0, 1), v(1, 0, 1), v(0, 1, 1), v(1, 1, 1)
    c = [
        f000,
        f100 - f000,
        f010 - f000,
        f001 - f000,
        f110 - f100 - f010 + f000,
        f101 - f100 - f001 + f000,
        f011 - f010 - f001 + f000,
        f111 - f110 - f101 - f011 + f100 + f010 + f001 - f000,
    ]
    coef = np.stack(c, axis=4).reshape(g.shape[0], nz * ny * nx, 8, 3)
    return np.concatenate([coef[:-1], coef[1:]], axis=2).reshape(-1, 16, 3)


@pytest.mark.parametrize("time_scale", [0.4, 60.0, 250.0])
def test_coefficient_pairs_are_numpys_bit_for_bit(time_scale):
    """The coefficient pairs the compiled query fills on first use equal the numpy construction bit for bit
    (signs of zero included), for windows of 2 to 12 knots, over episodes reusing the buffer (no row of an
    earlier episode is read); and every row of a random grid with -0.0 in it."""
    from auv_torchrl.ocean.roms_field import NXY, NZ, _fill_pair

    f = make_current_field({"kind": "roms", "intensity": 0.5, "time_scale": time_scale}, BOX, DURATION)
    rng = np.random.default_rng(1)
    knots = set()
    for seed in range(4):
        f.start_episode(np.random.default_rng(seed))
        knots.add(len(f._knot_t))
        fresh = make_current_field(
            {"kind": "roms", "intensity": 0.5, "time_scale": time_scale}, BOX, DURATION
        )
        fresh.start_episode(np.random.default_rng(seed))
        for t in np.linspace(-1.0, DURATION + 1.0, 40):
            pts = np.column_stack([rng.uniform(-60, 160, 3), rng.uniform(-90, 90, 3), rng.uniform(-1, 12, 3)])
            np.testing.assert_array_equal(f.velocity(float(t), pts), fresh.velocity(float(t), pts))
        ref = _numpy_pairs(f._grid.reshape(-1, NZ, NXY, NXY, 3))
        assert f._pairs.shape == ref.shape and 0 < f._ready.sum() < len(ref)
        got, want = f._pairs[f._ready], ref[f._ready]
        np.testing.assert_array_equal(got, want)
        assert (np.signbit(got) == np.signbit(want)).all()
    assert min(knots) >= (2 if time_scale < 1 else 4)
    g = np.random.default_rng(0).normal(size=(3, NZ, NXY, NXY, 3))
    g[0, 0, 0, 0, 0] = g[1, -1, -1, -1, 2] = g[1, 3, 4, 5, 1] = -0.0
    out = np.full((2 * NZ * NXY * NXY, 16, 3), np.nan)
    for row in range(len(out)):
        _fill_pair(g.reshape(-1, 3), row, out[row])
    ref = _numpy_pairs(g)
    np.testing.assert_array_equal(out, ref)
    assert (np.signbit(out) == np.signbit(ref)).all()
