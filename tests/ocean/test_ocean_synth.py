"""The synthetic ROMS file: conventions, region, bathymetry, determinism, round trip through the reader."""

import json
import subprocess
import sys

import netCDF4
import numpy as np
import pytest
from ocean_nc_tools import read

from auv_torchrl.ocean import DEFAULT_ROMS_FILE
from auv_torchrl.ocean.cli import main
from auv_torchrl.ocean.reader import RomsData
from auv_torchrl.ocean.synth import MAX_DEPTH, MEAN_DEPTH, generate


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    path = tmp_path_factory.mktemp("synth") / "small.nc"
    assert main(["synth", str(path), "--seed", "7", "--days", "0.25"]) == 0
    return path


def test_packaged_default_file():
    assert DEFAULT_ROMS_FILE.exists() and DEFAULT_ROMS_FILE.stat().st_size <= 5 * 1024 * 1024
    r = RomsData(DEFAULT_ROMS_FILE)
    assert r.time.size >= 49 and np.allclose(np.diff(r.time), 3600.0)  # hourly over >= 2 days
    assert r.vtransform == 2 and r.has_w and r.has_zeta
    check_region_and_bathymetry(r)


def check_region_and_bathymetry(r):
    assert r.lon.min() == pytest.approx(118.5) and r.lon.max() == pytest.approx(120.0)
    assert r.lat.min() == pytest.approx(20.75) and r.lat.max() == pytest.approx(22.25)
    wet = r.h[r.mask]
    assert wet.mean() == pytest.approx(MEAN_DEPTH, rel=0.02) and MEAN_DEPTH == 2495.88
    assert wet.max() == pytest.approx(MAX_DEPTH, rel=0.02) and MAX_DEPTH == 3650.54
    assert 0 < (~r.mask).sum() < 0.05 * r.mask.size  # a little land, masked


def test_roms_conventions(small):
    with netCDF4.Dataset(small) as ds:
        assert ds.type == "ROMS/TOMS history file"
        d = ds.dimensions
        assert len(d["xi_u"]) == len(d["xi_rho"]) - 1 and len(d["eta_v"]) == len(d["eta_rho"]) - 1
        assert len(d["s_w"]) == len(d["s_rho"]) + 1 and d["ocean_time"].isunlimited()
        assert ds["u"].dimensions == ("ocean_time", "s_rho", "eta_u", "xi_u")
        assert ds["v"].dimensions == ("ocean_time", "s_rho", "eta_v", "xi_v")
        assert ds["w"].dimensions == ("ocean_time", "s_w", "eta_rho", "xi_rho")
        for name in ("u", "v", "w", "zeta"):
            assert ds[name].dtype == np.int16 and "scale_factor" in ds[name].ncattrs()
            assert ds[name]._FillValue == -32767
        assert int(ds["Vtransform"][...]) == 2
        assert ds["ocean_time"].units.startswith("seconds since")
    u = read(small, "u")
    mask_u = read(small, "mask_u") > 0
    assert np.isnan(u[:, :, ~mask_u]).all() and np.isfinite(u[:, :, mask_u]).all()


def test_region_and_bathymetry_of_a_fresh_file(small):
    check_region_and_bathymetry(RomsData(small))


def test_deterministic_for_a_seed():
    a, b, c = generate(3, 0.1), generate(3, 0.1), generate(4, 0.1)
    for k in ("h", "u", "v", "w", "zeta"):
        np.testing.assert_array_equal(a[k], b[k])
    assert not np.allclose(np.nan_to_num(a["u"]), np.nan_to_num(c["u"]))


def test_round_trip_through_the_reader(small):
    """The reader's value at a rho point and an s-level equals the generator's arrays destaggered, within
    the int16 packing (1 mm/s for u, v; 1e-5 m/s for w)."""
    g = generate(7, 0.25)
    r = RomsData(small)
    mask = g["mask_rho"]
    for k in (0, 3, 6):
        u, v = np.nan_to_num(g["u"][k]), np.nan_to_num(g["v"][k])
        ur = 0.5 * (u[:, 1:-1, :-1] + u[:, 1:-1, 1:])
        vr = 0.5 * (v[:, :-1, 1:-1] + v[:, 1:, 1:-1])
        jj, ii = np.nonzero(mask[1:-1, 1:-1])
        sel = slice(0, None, 37)
        jj, ii = jj[sel] + 1, ii[sel] + 1
        zr = r.z_rho(k)
        for lev in (0, 5, 9):
            got = r.sample(
                g["ocean_time"][k], g["lon_rho"][jj, ii], g["lat_rho"][jj, ii], depth=-zr[lev, jj, ii]
            )
            np.testing.assert_allclose(got[:, 0], ur[lev, jj - 1, ii - 1], atol=1.01e-3)
            np.testing.assert_allclose(got[:, 1], vr[lev, jj - 1, ii - 1], atol=1.01e-3)


def test_flow_has_the_regions_character():
    """Surface-intensified jet/eddy (surface speeds far above deep ones), M2/K1 tides visible in the
    deep flow's time series, and a bottom boundary layer (slower at the deepest level than above it)."""
    g = generate(0, 2.0)
    u = np.nan_to_num(g["u"])
    assert np.abs(u[:, -1]).max() > 0.7
    assert np.abs(u[:, -1]).mean() > 1.5 * np.abs(u[:, 3]).mean()  # tides are depth-uniform
    assert np.abs(u[:, 0]).mean() < np.abs(u[:, 1]).mean()
    series = u[:, 2, 20, 20]
    spec = np.abs(np.fft.rfft(series - series.mean()))
    freqs = np.fft.rfftfreq(series.size, d=3600.0)
    top = freqs[np.argsort(spec)[-3:]]
    assert np.any(np.isclose(top, 1 / (12.42 * 3600), rtol=0.2)) or np.any(
        np.isclose(top, 1 / (23.93 * 3600), rtol=0.2)
    )


def test_info_and_probe_cli_on_the_packaged_file():
    out = subprocess.run(
        [sys.executable, "-m", "auv_torchrl.ocean.cli", "info", str(DEFAULT_ROMS_FILE), "--json"],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    ).stdout
    info = json.loads(out)
    assert info["depth"]["mean"] == pytest.approx(2495.88, rel=0.02) and info["dims"]["ocean_time"] >= 49
    assert info["lon"] == pytest.approx([118.5, 120.0])
    r = RomsData(DEFAULT_ROMS_FILE)
    zr = r.z_rho(5)
    j, i, lev = 20, 17, 4
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "auv_torchrl.ocean.cli",
            "probe",
            str(DEFAULT_ROMS_FILE),
            "--lon",
            repr(float(r.lon[j, i])),
            "--lat",
            repr(float(r.lat[j, i])),
            "--depth",
            repr(float(-zr[lev, j, i])),
            "--time",
            "2021-01-01T05:00:00",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    got = json.loads(res.stdout)
    assert set(got) == {"u_east", "v_north", "w_up"}
    ue, vn, _, _ = r.snapshot(5)
    assert got["u_east"] == pytest.approx(ue[lev, j, i], abs=1e-9)
    assert got["v_north"] == pytest.approx(vn[lev, j, i], abs=1e-9)


def test_packaged_file_is_what_synth_writes(tmp_path):
    """The shipped default is reproducible: `auv-ocean synth OUT --seed 0 --days 3` writes the same data, to the
    last bits that numpy's SIMD exp / sin leave to the CPU (the bathymetry h: 18 of 1600 values 1-2 ulp apart
    between an AVX-512 and an AVX2 machine; everything else bit-identical there)."""
    out = tmp_path / "again.nc"
    assert main(["synth", str(out), "--seed", "0", "--days", "3"]) == 0
    for name in ("h", "mask_rho", "lon_rho", "ocean_time", "u", "v", "w", "zeta"):
        np.testing.assert_array_max_ulp(read(out, name), read(DEFAULT_ROMS_FILE, name), maxulp=4)
