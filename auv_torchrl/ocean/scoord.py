"""The s-coordinate of a ROMS file (Vtransform, hc, s and Cs at rho and w levels), read and checked."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from auv_torchrl.errors import OceanDataError
from auv_torchrl.ocean.vertical import s_levels, stretching


class SCoord(NamedTuple):
    vtransform: int
    hc: float
    s_rho: np.ndarray
    s_w: np.ndarray
    cs_r: np.ndarray
    cs_w: np.ndarray


def filled(a) -> np.ndarray:
    return np.ma.filled(np.ma.asarray(a).astype(np.float64), np.nan)


def read_scalar(ds, name, path):
    if name not in ds.variables:
        return None
    v = filled(ds.variables[name][...]).ravel()
    if v.size != 1 or not np.isfinite(v[0]):
        raise OceanDataError(f"{path}: s-coordinate parameter {name!r} is not a finite scalar")
    return float(v[0])


def read_scoord(ds, path, n: int, h_min: float) -> SCoord:
    """The s-coordinate of `n` levels from an open netCDF4 dataset; h_min: the shallowest wet depth (m)."""
    vt = read_scalar(ds, "Vtransform", path)
    hc = read_scalar(ds, "hc", path)
    if vt is None or hc is None:
        missing = [k for k, x in (("Vtransform", vt), ("hc", hc)) if x is None]
        raise OceanDataError(f"{path}: s-coordinate parameter(s) {missing} missing")
    vtransform = int(vt)
    if vtransform not in (1, 2):
        raise OceanDataError(f"{path}: Vtransform must be 1 or 2, got {vtransform}")
    if vtransform == 1 and hc > h_min:
        raise OceanDataError(f"{path}: Vtransform 1 needs hc <= min(h), got hc={hc}, min(h)={h_min}")
    s_rho, s_w = s_levels(n, "rho"), s_levels(n, "w")
    if "s_rho" in ds.variables:
        s_rho = filled(ds["s_rho"][...])
    if "s_w" in ds.variables:  # otherwise rebuilt from its dimension: (k - N)/N
        s_w = filled(ds["s_w"][...])
    if "Cs_r" in ds.variables and "Cs_w" in ds.variables:
        cs_r, cs_w = filled(ds["Cs_r"][...]), filled(ds["Cs_w"][...])
    else:
        vs, ts, tb = (read_scalar(ds, k, path) for k in ("Vstretching", "theta_s", "theta_b"))
        if vs is None or ts is None or tb is None:
            raise OceanDataError(
                f"{path}: s-coordinate parameters missing: need Cs_r and Cs_w, or Vstretching, theta_s, theta_b"
            )
        if int(vs) not in (1, 2, 3, 4):
            raise OceanDataError(f"{path}: Vstretching must be 1, 2, 3 or 4, got {int(vs)}")
        cs_r, cs_w = (
            stretching(int(vs), s_rho, ts, tb),
            stretching(int(vs), s_w, ts, tb),
        )
    for name, a, k in (
        ("s_rho", s_rho, n),
        ("Cs_r", cs_r, n),
        ("s_w", s_w, n + 1),
        ("Cs_w", cs_w, n + 1),
    ):
        if a.shape != (k,) or not np.isfinite(a).all():
            raise OceanDataError(f"{path}: {name} must hold {k} finite values, got shape {a.shape}")
    return SCoord(vtransform, hc, s_rho, s_w, cs_r, cs_w)
