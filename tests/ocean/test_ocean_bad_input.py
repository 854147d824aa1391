"""Every bad input gives one clear error naming the file and the problem; the CLI exits 2 without a
traceback and leaves no partial file. Broken files are made in tmp_path from the real ones."""

import subprocess
import sys
import warnings

import numpy as np
import pytest
from ocean_nc_tools import copy_nc

from auv_torchrl.errors import OceanDataError, OutOfDomainError
from auv_torchrl.ocean.cli import main
from auv_torchrl.ocean.reader import RomsData


def broken(roms_files, tmp_path, **kw):
    return copy_nc(roms_files[0], tmp_path / "broken.nc", **kw)


CASES = {
    "not_netcdf": (None, "not a readable netCDF"),
    "truncated": (None, "not a readable netCDF|truncated"),
    "no_u": (dict(drop={"u"}), "'u' is missing"),
    "no_v": (dict(drop={"v"}), "'v' is missing"),
    "no_h": (dict(drop={"h"}), "'h' is missing"),
    "no_hc": (dict(drop={"hc"}), r"s-coordinate parameter.*hc"),
    "no_vtransform": (dict(drop={"Vtransform"}), r"s-coordinate parameter.*Vtransform"),
    "no_stretching": (dict(drop={"Cs_r", "Cs_w", "theta_s"}), "s-coordinate parameters missing"),
    "bad_stagger": (dict(alias={"u": "v"}), "staggered shapes do not fit a C-grid"),
    "lonlat_zero": (dict(replace={"lon_rho": np.zeros_like, "lat_rho": np.zeros_like}), "no geography"),
    "all_nan_velocity": (dict(replace={"u": lambda a: np.full_like(a, -32767)}), "all NaN"),
}


def make(case, roms_files, tmp_path):
    kw, _ = CASES[case]
    if case == "not_netcdf":
        p = tmp_path / "text.nc"
        p.write_text("this is not a netCDF file\n")
        return p
    if case == "truncated":
        p = tmp_path / "truncated.nc"
        p.write_bytes(roms_files[0].read_bytes()[:200_000])
        return p
    return broken(roms_files, tmp_path, **kw)


@pytest.mark.parametrize("case", sorted(CASES))
def test_reader_names_file_and_problem(case, roms_files, tmp_path):
    path = make(case, roms_files, tmp_path)
    with pytest.raises(OceanDataError, match=CASES[case][1]) as e:
        RomsData(path)
    assert str(path) in str(e.value)


@pytest.mark.parametrize("case", ["not_netcdf", "truncated", "no_u", "bad_stagger", "all_nan_velocity"])
def test_cli_exit_2_one_line_no_traceback(case, roms_files, tmp_path):
    path = make(case, roms_files, tmp_path)
    cmd = [sys.executable, "-m", "auv_torchrl.ocean.cli", "info", str(path)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    assert "Traceback" not in res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("auv-ocean: error:")]
    assert len(lines) == 1 and str(path) in lines[0]


def test_missing_w_warns_and_gives_zero(roms_files, tmp_path):
    path = broken(roms_files, tmp_path, drop={"w"})
    with pytest.warns(UserWarning, match="no 'w'"):
        r = RomsData(path)
    v = r.sample(r.time[0], 5.67, 59.03, depth=3.0)
    assert v[0, 2] == 0.0 and np.hypot(v[0, 0], v[0, 1]) > 0


def test_files_out_of_order(roms_files):
    with pytest.raises(OceanDataError, match="not strictly increasing"):
        RomsData([roms_files[1], roms_files[0]])


def test_probe_out_of_range_and_on_land(roms_files, capsys):
    f1, f2 = str(roms_files[0]), str(roms_files[1])
    base = ["probe", f1, f2, "--lon", "5.67", "--lat", "59.03", "--depth", "3"]
    assert main(base + ["--time", "2021-06-30T07:00"]) == 2
    assert "outside the data span" in capsys.readouterr().err
    assert (
        main(["probe", f1, "--lon", "9.0", "--lat", "59.03", "--depth", "3", "--time", "2021-06-30T02:00"])
        == 2
    )
    assert "outside the ROMS grid" in capsys.readouterr().err
    r = RomsData(roms_files[0])
    j, i = np.argwhere(~r.mask)[0]
    args = [
        "probe",
        f1,
        "--lon",
        str(r.lon[j, i]),
        "--lat",
        str(r.lat[j, i]),
        "--depth",
        "1",
        "--time",
        "2021-06-30T02:00",
    ]
    assert main(args) == 2
    assert "on land" in capsys.readouterr().err
    assert main(base[:1] + [f1] + base[3:] + ["--depth", "500", "--time", "2021-06-30T02:00"]) == 2
    assert "below the seabed" in capsys.readouterr().err


def test_point_and_time_errors_are_out_of_domain(roms_files):
    r = RomsData(roms_files)
    with pytest.raises(OutOfDomainError):
        r.sample(r.time[0] - 1.0, 5.67, 59.03, depth=1.0)
    with pytest.raises(OutOfDomainError):
        r.sample(r.time[0], 5.67, 60.0, depth=1.0)


def test_synth_failure_leaves_no_partial_file(tmp_path, capsys):
    target = tmp_path / "out.nc"
    target.mkdir()  # renaming onto a directory fails after the data is written
    assert main(["synth", str(target), "--days", "0.1"]) == 2
    assert "auv-ocean: error:" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.nc"] and target.is_dir()
    assert main(["synth", str(tmp_path / "x.nc"), "--days", "0"]) == 2
    assert not (tmp_path / "x.nc").exists()
    assert main(["synth", str(tmp_path / "nodir" / "x.nc")]) == 2


def test_no_warning_noise_on_good_files(roms_files):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        RomsData(roms_files).close()


def test_files_with_other_time_units_are_converted(roms_files, tmp_path):
    """Concatenation converts each file's ocean_time to the first file's units (here hours since another
    reference): the result equals reading the originals."""
    ref = RomsData(roms_files)
    hours = copy_nc(
        roms_files[1],
        tmp_path / "f2_hours.nc",
        replace={"ocean_time": lambda t: (t - ref.time[0]) / 3600.0},
        attrs={"ocean_time": {"units": "hours since 2021-06-30 01:00:00"}},
    )
    r = RomsData([roms_files[0], hours])
    np.testing.assert_allclose(r.time, ref.time, atol=1e-3)
    t = 0.5 * (ref.time[2] + ref.time[3])
    np.testing.assert_allclose(
        r.sample(t, 5.67, 59.03, depth=2.0), ref.sample(t, 5.67, 59.03, depth=2.0), atol=1e-9
    )


def test_mask_of_the_wrong_shape(roms_files, tmp_path):
    path = broken(roms_files, tmp_path, alias={"mask_u": "mask_v"})
    with pytest.raises(OceanDataError, match="mask_u must be"):
        RomsData(path)


def test_grids_that_differ(roms_files, tmp_path):
    deeper = copy_nc(roms_files[1], tmp_path / "f2.nc", replace={"h": lambda h: h + 1.0})
    with pytest.raises(OceanDataError, match="bathymetry h differs") as e:
        RomsData([roms_files[0], deeper])
    assert str(deeper) in str(e.value)
