"""Analytic current fields, the intensity contract, and the Ornstein-Uhlenbeck turbulence."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_torchrl.config import compose
from auv_torchrl.errors import ConfigError
from auv_torchrl.ocean import OrnsteinUhlenbeck, make_current_field
from auv_torchrl.ocean.field import strength_points, strength_times

BOX = ((-10.0, 110.0), (-30.0, 30.0), (0.0, 12.0))


def mc_strength(field, n=4000, seed=1):
    """Independent Monte-Carlo estimate of the mean horizontal speed over the box and the window."""
    rng = np.random.default_rng(seed)
    lo = np.array([b[0] for b in field.box])
    hi = np.array([b[1] for b in field.box])
    total = 0.0
    nt = 200  # stratified in time
    times = (np.arange(nt) + rng.random(nt)) / nt * field.duration_s
    for t in times:
        pts = lo + (hi - lo) * rng.random((n // nt, 3))
        v = field.velocity(float(t), pts)
        total += np.hypot(v[:, 0], v[:, 1]).mean()
    return total / len(times)


def test_uniform_speed_and_direction():
    f = make_current_field({"kind": "uniform", "intensity": 0.8, "direction_deg": 90.0}, BOX, 150.0)
    v = f.velocity(3.0, np.array([[0.0, 0.0, 1.0], [50.0, 10.0, 5.0], [100.0, -20.0, 11.0]]))
    assert v.shape == (3, 3) and v.dtype == np.float64
    np.testing.assert_allclose(v, [[0.0, 0.8, 0.0]] * 3, atol=1e-12)
    assert f.intensity == 0.8


def test_none_is_still_water():
    cfg = compose(["current=none"]).current
    f = make_current_field(cfg, BOX, 150.0)
    f.start_episode(np.random.default_rng(5))
    assert f.intensity == 0.0
    assert not f.velocity(1.0, np.ones((3, 3))).any()


def test_uniform_from_hydra_config():
    cfg = compose(["current=uniform", "current.intensity=0.3"]).current
    f = make_current_field(cfg, BOX, 150.0)
    v = f.velocity(0.0, np.zeros((1, 3)))[0]
    assert math.isclose(math.hypot(v[0], v[1]), 0.3)
    assert math.isclose(math.degrees(math.atan2(v[1], v[0])), cfg.direction_deg)


@settings(max_examples=25, deadline=None)
@given(lo=st.floats(0.0, 1.0), width=st.floats(0.0, 1.0), seed=st.integers(0, 2**32 - 1))
def test_intensity_range_draw_and_tidal_scaling(lo, width, seed):
    """Domain randomisation: each episode's intensity lies in the range and the tidal field's strength
    (the documented quadrature) equals it exactly; an independent Monte-Carlo mean agrees."""
    f = make_current_field({"kind": "tidal", "intensity_range": [lo, lo + width]}, BOX, 150.0)
    f.start_episode(np.random.default_rng(seed))
    assert lo <= f.intensity <= lo + width
    assert math.isclose(f.strength(), f.intensity, rel_tol=1e-9, abs_tol=1e-12)
    assert mc_strength(f) == pytest.approx(f.intensity, rel=0.05, abs=1e-9)


def test_episode_is_deterministic_given_rng():
    cfg = {"kind": "tidal", "intensity_range": [0.0, 1.0], "turbulence": 0.2}
    pts = np.array([[1.0, 2.0, 3.0]] * 3)
    runs = []
    for _ in range(2):
        f = make_current_field(cfg, BOX, 60.0)
        f.start_episode(np.random.default_rng(42))
        runs.append(np.stack([f.velocity(0.05 * k, pts) for k in range(50)]))
    np.testing.assert_array_equal(runs[0], runs[1])
    f.start_episode(np.random.default_rng(43))
    other = np.stack([f.velocity(0.05 * k, pts) for k in range(50)])
    assert not np.array_equal(other, runs[0])


def test_strength_quadrature_covers_box_and_window():
    pts = strength_points(BOX)
    for axis, (lo, hi) in enumerate(BOX):  # midpoint cells: centred in the box, inside it
        assert lo < pts[:, axis].min() < pts[:, axis].max() < hi
        assert pts[:, axis].mean() == pytest.approx((lo + hi) / 2)
    t = strength_times(150.0)
    assert 0.0 < t[0] < t[-1] < 150.0 and t.mean() == pytest.approx(75.0)


@pytest.mark.parametrize(
    "cfg",
    [
        {"kind": "uniform", "intensity": None},
        {"kind": "uniform", "intensity": -1.0},
        {"kind": "uniform", "intensity_range": [0.5, 0.1]},
        {"kind": "whirlpool"},
        {"kind": "uniform", "intensity": 0.5, "turbulence": -0.1},
        {"kind": "uniform", "intensity": 0.5, "flip_v_prob": 1.5},
    ],
)
def test_bad_configs_name_the_problem(cfg):
    with pytest.raises(ConfigError, match="current|kind"):
        make_current_field(cfg, BOX, 150.0)


def test_bad_box():
    with pytest.raises(ConfigError, match="box"):
        make_current_field({"kind": "uniform"}, ((0, 1), (2, 1), (0, 1)), 10.0)


@settings(max_examples=20, deadline=None)
@given(dt_over_tau=st.floats(0.02, 3.0), seed=st.integers(0, 2**32 - 1))
def test_ou_stationary_variance_does_not_depend_on_dt(dt_over_tau, seed):
    """From x0 = mean + 4 sigma, after 6 tau the ensemble has reverted to the mean, its variance is
    sigma^2 and it is Gaussian (kurtosis 3; uniform noise would give less), whatever the step."""
    tau, sigma, mean, n_paths = 5.0, 0.3, 0.7, 6000
    ou = OrnsteinUhlenbeck(np.full(n_paths, sigma), tau, mean, np.random.default_rng(seed))
    ou.reset(np.random.default_rng(seed), x0=mean + 4 * sigma)
    dt = dt_over_tau * tau
    for _ in range(int(math.ceil(6 * tau / dt))):
        x = ou.step(dt)
    assert abs(x.mean() - mean) < 5 * sigma / math.sqrt(n_paths) + 4 * sigma * math.exp(-6)
    assert x.var() == pytest.approx(sigma**2, rel=0.08)
    kurt = ((x - x.mean()) ** 4).mean() / x.var() ** 2
    assert kurt == pytest.approx(3.0, abs=0.35)


def test_turbulence_std_is_fraction_of_intensity():
    f = make_current_field(
        {"kind": "uniform", "intensity": 0.5, "turbulence": 0.2, "turbulence_tau_s": 2.0}, BOX, 1e4
    )
    f.start_episode(np.random.default_rng(0))
    p = np.zeros((1, 3))
    v = np.stack([f.velocity(1.0 * k, p)[0] for k in range(1, 20000)])
    assert v[:, 0].mean() == pytest.approx(0.5, abs=0.02)  # reverts to the deterministic current
    assert v[:, 0].std() == pytest.approx(0.1, rel=0.1)


def test_sum_of_fields_is_scaled_as_a_whole():
    """kind=sum: components keep their shares (east 0.3 + north 0.4 -> strength 0.5), the sum is rescaled
    to the intensity (1.0 -> (0.6, 0.8)); a ROMS + tidal sum meets the intensity too."""
    cfg = {
        "kind": "sum",
        "intensity": 1.0,
        "components": [
            {"kind": "uniform", "intensity": 0.3, "direction_deg": 0.0},
            {"kind": "uniform", "intensity": 0.4, "direction_deg": 90.0},
        ],
    }
    f = make_current_field(cfg, BOX, 150.0)
    np.testing.assert_allclose(f.velocity(1.0, np.zeros((2, 3))), [[0.6, 0.8, 0.0]] * 2, atol=1e-12)
    cfg = {
        "kind": "sum",
        "intensity": 0.7,
        "components": [{"kind": "roms"}, {"kind": "tidal", "intensity": 0.1}],
    }
    f = make_current_field(cfg, BOX, 150.0)
    f.start_episode(np.random.default_rng(9))
    assert f.strength() == pytest.approx(0.7, rel=1e-9)
    with pytest.raises(ConfigError, match="components"):
        make_current_field({"kind": "sum", "intensity": 1.0}, BOX, 150.0)


@pytest.mark.parametrize("kind", ["tidal", "roms"])
def test_flip_v_negates_north_only_in_the_episodes_drawn(kind):
    """flip_v_prob: per episode, v (north) negated with that chance; u, w, the speed and the data window are the
    unflipped field's, so an episode is the same ocean mirrored about east or not at all."""
    pts = np.array([[5.0, -3.0, 2.0], [60.0, 4.0, 3.0], [100.0, 0.0, 1.0]])
    plain = make_current_field({"kind": kind, "intensity": 0.5, "turbulence": 0.1}, BOX, 150.0)
    flip = make_current_field(
        {"kind": kind, "intensity": 0.5, "turbulence": 0.1, "flip_v_prob": 0.5}, BOX, 150.0
    )
    flipped = 0
    for ep in range(40):
        for f in (plain, flip):
            f.start_episode(np.random.default_rng(ep))
        for t in (0.0, 40.0, 90.0):
            a, b = plain.velocity(t, pts), flip.velocity(t, pts)
            np.testing.assert_array_equal(b[:, [0, 2]], a[:, [0, 2]])
            np.testing.assert_array_equal(b[:, 1], -a[:, 1] if flip.flip_v else a[:, 1])
        assert abs(a[:, 1]).max() > 0 and flip.strength() == pytest.approx(plain.strength())
        flipped += flip.flip_v
    assert 8 <= flipped <= 32  # Binomial(40, 0.5): outside this with probability < 1e-4


def test_a_partial_current_config_is_completed_from_the_packaged_yaml():
    """The field's settings have one source: what a config leaves out is conf/current/roms.yaml's value."""
    from omegaconf import OmegaConf

    from auv_torchrl.config import CONF_DIR
    from auv_torchrl.ocean.make import current_config

    yaml = OmegaConf.load(CONF_DIR / "current" / "roms.yaml")
    cfg = current_config({"kind": "uniform", "intensity": 0.8})
    assert cfg.kind == "uniform" and cfg.intensity == 0.8
    for key in ("time_scale", "direction_deg", "turbulence_tau_s", "anchor_lon", "z0", "bottom"):
        assert cfg[key] == yaml[key], key
    with pytest.raises(ConfigError, match="intensty"):
        make_current_field({"kind": "uniform", "intensty": 0.8}, BOX, 150.0)
