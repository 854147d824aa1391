"""ROMS reader against the real NorFjords files: values, s-coordinate depths, time interpolation."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from ocean_nc_tools import read

from auv_torchrl.errors import OutOfDomainError
from auv_torchrl.ocean.reader import RomsData
from auv_torchrl.ocean.vertical import s_levels, stretching, z_levels


@pytest.fixture(scope="module")
def both(roms_files):
    r = RomsData(roms_files)
    yield r
    r.close()


def direct(path, k):
    """Expected east/north velocity at rho points of snapshot k of one file, from raw netCDF4 reads:
    fill/land = 0, u averaged along xi and v along eta to interior rho points, rotated by angle."""
    u = np.nan_to_num(read(path, "u")[k])
    v = np.nan_to_num(read(path, "v")[k])
    ang = read(path, "angle")
    ur = 0.5 * (u[:, 1:-1, :-1] + u[:, 1:-1, 1:])  # interior rho points [N, eta-2, xi-2]
    vr = 0.5 * (v[:, :-1, 1:-1] + v[:, 1:, 1:-1])
    a = ang[1:-1, 1:-1]
    return ur * np.cos(a) - vr * np.sin(a), ur * np.sin(a) + vr * np.cos(a)


def z_rho_direct(path, k):
    """z of rho levels from the file's own Vtransform 2 formula terms (s_rho, Cs_r, hc, h, zeta)."""
    s, c = read(path, "s_rho"), read(path, "Cs_r")
    hc, h = float(read(path, "hc")), read(path, "h")
    zeta = np.nan_to_num(read(path, "zeta")[k])
    z0 = (hc * s[:, None, None] + h[None] * c[:, None, None]) / (hc + h[None])
    return zeta[None] + (zeta[None] + h[None]) * z0


@pytest.mark.parametrize("file_index", [0, 1])
def test_values_at_rho_points_equal_direct_reads(roms_files, both, file_index):
    path = roms_files[file_index]
    times = read(path, "ocean_time")
    lon, lat, mask = read(path, "lon_rho"), read(path, "lat_rho"), read(path, "mask_rho") > 0
    jj, ii = np.nonzero(mask[1:-1, 1:-1])
    for k, t in enumerate(times):
        ue, vn = direct(path, k)
        zr = z_rho_direct(path, k)
        for lev in (0, 7, 20, 34):
            got = both.sample(t, lon[jj + 1, ii + 1], lat[jj + 1, ii + 1], depth=-zr[lev, jj + 1, ii + 1])
            np.testing.assert_allclose(got[:, 0], ue[lev, jj, ii], atol=1e-9)
            np.testing.assert_allclose(got[:, 1], vn[lev, jj, ii], atol=1e-9)


def test_w_is_interpolated_in_z_between_w_levels(roms_files, both):
    path = roms_files[0]
    w = np.nan_to_num(read(path, "w")[1])
    cs_w, hc, h = read(path, "Cs_w"), float(read(path, "hc")), read(path, "h")
    zeta = np.nan_to_num(read(path, "zeta")[1])
    s_w = np.linspace(-1, 0, 36)
    zw = zeta + (zeta + h) * (hc * s_w[:, None, None] + h * cs_w[:, None, None]) / (hc + h)
    lon, lat = read(path, "lon_rho"), read(path, "lat_rho")
    for j, i in [(2, 3), (6, 12), (8, 5)]:
        for depth in (1.3, 0.37 * h[j, i], h[j, i] - 0.4):
            got = both.sample(read(path, "ocean_time")[1], lon[j, i], lat[j, i], depth=depth)[0, 2]
            assert got == pytest.approx(np.interp(-depth, zw[:, j, i], w[:, j, i]), abs=1e-12)


def test_rotation_is_applied(roms_files, both):
    """The grid is rotated ~64 deg: east/north differ from the grid components but keep the speed."""
    path = roms_files[0]
    assert 1.12 < read(path, "angle").mean() < 1.13
    ue, vn, _, _ = both.snapshot(0)
    u = np.nan_to_num(read(path, "u")[0])
    ur = 0.5 * (u[:, :, :-1] + u[:, :, 1:])
    assert not np.allclose(ue[:, :, 1:-1], ur)
    v = np.nan_to_num(read(path, "v")[0])
    vr = 0.5 * (v[:, :-1, :] + v[:, 1:, :])
    np.testing.assert_allclose(
        np.hypot(ue, vn)[:, 1:-1, 1:-1], np.hypot(ur[:, 1:-1], vr[:, :, 1:-1])[:, :, :], atol=1e-12
    )


def test_land_is_zero_and_point_on_land_is_refused(roms_files, both):
    mask = read(roms_files[0], "mask_rho") > 0
    ue, vn, w, _ = both.snapshot(2)
    assert not ue[:, ~mask].any() and not vn[:, ~mask].any() and not w[:, ~mask].any()
    j, i = np.argwhere(~mask)[0]
    lon, lat = read(roms_files[0], "lon_rho")[j, i], read(roms_files[0], "lat_rho")[j, i]
    with pytest.raises(OutOfDomainError, match="on land"):
        both.sample(both.time[0], lon, lat, depth=1.0)


def test_s_w_is_rebuilt_and_stretching_matches_the_file(roms_files, both):
    path = roms_files[0]
    np.testing.assert_allclose(both.s_w, np.linspace(-1.0, 0.0, 36), atol=1e-15)
    ts, tb = float(read(path, "theta_s")), float(read(path, "theta_b"))
    np.testing.assert_allclose(stretching(2, s_levels(35, "rho"), ts, tb), read(path, "Cs_r"), atol=1e-12)
    np.testing.assert_allclose(stretching(2, s_levels(35, "w"), ts, tb), read(path, "Cs_w"), atol=1e-12)
    np.testing.assert_allclose(s_levels(35, "rho"), read(path, "s_rho"), atol=1e-12)
    for k in range(3):
        np.testing.assert_allclose(
            both.z_rho(k)[:, both.mask], z_rho_direct(path, k)[:, both.mask], atol=1e-9
        )


@pytest.mark.parametrize("vs", [1, 2, 3, 4])
@pytest.mark.parametrize("vt", [1, 2])
def test_s_coordinate_depths_follow_the_formulas(vs, vt):
    """C(s) spans [-1, 0] monotonically; z runs from -h at s=-1 to zeta at s=0, ordered, for both
    transforms; and each transform equals its textbook formula."""
    n, ts, tb, hc = 30, 5.0, 0.5 if vs == 1 else 2.0, 20.0
    sw = s_levels(n, "w")
    c = stretching(vs, sw, ts, tb)
    assert c[0] == pytest.approx(-1.0, abs=1e-12) and c[-1] == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.diff(c) > 0)
    h = np.array([[5.0 if vt == 2 else hc, 40.0], [400.0, 3650.0]])  # Vtransform 1 needs hc <= h
    zeta = np.array([[0.3, -0.2], [0.0, 1.1]])
    z = z_levels(vt, sw, c, hc, h, zeta)
    np.testing.assert_allclose(z[0], -h, atol=1e-9)
    np.testing.assert_allclose(z[-1], zeta, atol=1e-9)
    assert np.all(np.diff(z, axis=0) > 0)
    s3, c3 = sw[:, None, None], c[:, None, None]
    if vt == 1:
        expect = hc * s3 + (h - hc) * c3 + zeta * (1 + (hc * s3 + (h - hc) * c3) / h)
    else:
        expect = zeta + (zeta + h) * (hc * s3 + h * c3) / (hc + h)
    np.testing.assert_allclose(z, expect, atol=1e-9)


def test_stretching_closed_forms():
    s = s_levels(20, "rho")
    np.testing.assert_allclose(stretching(1, s, 4.0, 0.0), np.sinh(4 * s) / np.sinh(4.0), atol=1e-14)
    csur = (1 - np.cosh(6 * s)) / (np.cosh(6.0) - 1)
    np.testing.assert_allclose(stretching(4, s, 6.0, 0.0), csur, atol=1e-14)
    np.testing.assert_allclose(stretching(2, s, 6.0, 0.0), csur, atol=1e-14)
    np.testing.assert_allclose(
        stretching(4, s, 6.0, 3.0), (np.exp(3 * csur) - 1) / (1 - np.exp(-3.0)), atol=1e-14
    )


@settings(max_examples=20, deadline=None)
@given(frac=st.floats(0.0, 1.0), point=st.sampled_from([(2, 3), (7, 4), (9, 1)]), depth=st.floats(0.5, 4.5))
def test_time_interpolation_is_linear_across_the_two_files(roms_files, frac, point, depth):
    """Between the last snapshot of forcing_1 (03:00) and the first of forcing_2 (04:00) the value at a
    fixed point and depth is the linear blend of the two snapshots."""
    r = RomsData(roms_files)
    j, i = point
    lon, lat = r.lon[j, i], r.lat[j, i]
    ta, tb = read(roms_files[0], "ocean_time")[-1], read(roms_files[1], "ocean_time")[0]
    va = RomsData(roms_files[0]).sample(ta, lon, lat, depth=depth)
    vb = RomsData(roms_files[1]).sample(tb, lon, lat, depth=depth)
    got = r.sample(ta + frac * (tb - ta), lon, lat, depth=depth)
    np.testing.assert_allclose(got, (1 - frac) * va + frac * vb, atol=1e-12)


def test_iso_time_and_seconds_agree(both):
    t = both.time[1] + 1800.0
    lon, lat = both.lon[3, 3], both.lat[3, 3]
    np.testing.assert_array_equal(
        both.sample("2021-06-30T02:30:00", lon, lat, depth=2.0), both.sample(t, lon, lat, depth=2.0)
    )


def test_bottom_rule_below_the_deepest_rho_level(roms_files):
    j, i = 7, 4
    logr = RomsData(roms_files, bottom="log", z0=0.01)
    const = RomsData(roms_files, bottom="constant")
    h = logr.h[j, i]
    zr0 = logr.z_rho(0)[0, j, i]
    hab_b = zr0 + h
    lon, lat, t = logr.lon[j, i], logr.lat[j, i], logr.time[0]
    ub = logr.sample(t, lon, lat, depth=-zr0)[0]
    for hab in (0.5 * hab_b, 0.1 * hab_b):
        c = const.sample(t, lon, lat, depth=h - hab)[0]
        lg = logr.sample(t, lon, lat, depth=h - hab)[0]
        np.testing.assert_allclose(c[:2], ub[:2], atol=1e-12)
        np.testing.assert_allclose(lg[:2], ub[:2] * np.log(hab / 0.01) / np.log(hab_b / 0.01), atol=1e-12)
    assert not logr.sample(t, lon, lat, depth=h)[0, :2].any()  # no slip at the seabed
    with pytest.raises(OutOfDomainError, match="below the seabed"):
        logr.sample(t, lon, lat, depth=h + 1.0)


def test_time_outside_policies(roms_files):
    lon, lat = 5.67, 59.03
    err = RomsData(roms_files)
    with pytest.raises(OutOfDomainError, match="outside the data span"):
        err.sample(err.time[-1] + 10.0, lon, lat, depth=2.0)
    clamp = RomsData(roms_files, time_outside="clamp")
    np.testing.assert_array_equal(
        clamp.sample(clamp.time[-1] + 5e3, lon, lat, depth=2.0),
        clamp.sample(clamp.time[-1], lon, lat, depth=2.0),
    )
    per = RomsData(roms_files, time_outside="periodic")
    span = per.time[-1] - per.time[0]
    np.testing.assert_allclose(
        per.sample(per.time[1] + 600 + span, lon, lat, depth=2.0),
        per.sample(per.time[1] + 600, lon, lat, depth=2.0),
    )


def test_point_off_the_grid(both):
    with pytest.raises(OutOfDomainError, match="outside the ROMS grid"):
        both.sample(both.time[0], 5.8, 59.03, depth=2.0)


def test_matches_the_figures_in_source_md(roms_files):
    """Independent figures from ../shared/data/roms/SOURCE.md: max |(u, v)| averaged to interior rho
    points 0.644 m/s (forcing_1) and 0.418 m/s (forcing_2); wet z_rho spans -67.0 to 0.05 m."""
    for path, expect in zip(roms_files, (0.644, 0.418), strict=True):
        r = RomsData(path)
        top = 0.0
        for it in range(r.time.size):
            ue, vn, _, _ = r.snapshot(it)
            top = max(top, np.hypot(ue, vn)[:, 1:-1, 1:-1][:, r.mask[1:-1, 1:-1]].max())
        assert top == pytest.approx(expect, abs=6e-4)
    r = RomsData(roms_files)
    z = np.concatenate([r.z_rho(k)[:, r.mask] for k in range(r.time.size)], axis=None)
    assert z.min() == pytest.approx(-67.0, abs=0.06) and z.max() == pytest.approx(0.05, abs=0.01)


def test_vtransform_1_file_without_cs_curves(roms_files, tmp_path):
    """A variant of the real file with Vtransform 1, hc = 5 m and no Cs_r/Cs_w: the reader rebuilds the
    curves from Vstretching/theta_s/theta_b (equal to the original file's) and the Vtransform 1 depths."""
    from ocean_nc_tools import copy_nc

    from auv_torchrl.errors import OceanDataError

    src = roms_files[0]
    v1 = copy_nc(
        src,
        tmp_path / "vt1.nc",
        drop={"Cs_r", "Cs_w"},
        replace={"Vtransform": lambda a: a * 0 + 1, "hc": lambda a: a * 0 + 5.0},
    )
    r = RomsData(v1)
    np.testing.assert_allclose(r.cs_r, read(src, "Cs_r"), atol=1e-12)
    np.testing.assert_allclose(r.cs_w, read(src, "Cs_w"), atol=1e-12)
    h, zeta = read(src, "h"), np.nan_to_num(read(src, "zeta")[1])
    s, c = read(src, "s_rho")[:, None, None], read(src, "Cs_r")[:, None, None]
    z0 = 5.0 * s + (h - 5.0) * c
    np.testing.assert_allclose(r.z_rho(1)[:, r.mask], (z0 + zeta * (1 + z0 / h))[:, r.mask], atol=1e-9)
    bad = copy_nc(src, tmp_path / "vt1_hc.nc", replace={"Vtransform": lambda a: a * 0 + 1})
    with pytest.raises(OceanDataError, match="Vtransform 1 needs hc"):
        RomsData(bad)


def test_int16_unpacking_by_hand(roms_files, both):
    """Independent of netCDF4's auto-decoding: raw int16 * scale_factor + add_offset, _FillValue = land,
    averaged and rotated by hand, equals the reader's snapshot at interior wet rho points."""
    import netCDF4

    path = roms_files[1]
    with netCDF4.Dataset(path) as ds:
        ds.set_auto_maskandscale(False)
        out = {}
        for name in ("u", "v"):
            var = ds[name]
            raw = var[1].astype(np.int64)
            val = raw * float(var.scale_factor) + float(var.add_offset)
            out[name] = np.where(raw == int(var._FillValue), 0.0, val)
        ang = ds["angle"][...]
        mask = ds["mask_rho"][...] > 0
    ur = 0.5 * (out["u"][:, 1:-1, :-1] + out["u"][:, 1:-1, 1:])
    vr = 0.5 * (out["v"][:, :-1, 1:-1] + out["v"][:, 1:, 1:-1])
    a = ang[1:-1, 1:-1]
    ue, vn, _, _ = both.snapshot(4)  # forcing_2 index 1 = global snapshot 4
    inner = mask[1:-1, 1:-1]
    np.testing.assert_allclose(
        ue[:, 1:-1, 1:-1][:, inner], (ur * np.cos(a) - vr * np.sin(a))[:, inner], atol=1e-12
    )
    np.testing.assert_allclose(
        vn[:, 1:-1, 1:-1][:, inner], (ur * np.sin(a) + vr * np.cos(a))[:, inner], atol=1e-12
    )
