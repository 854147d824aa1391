"""Synthetic ROMS history file of the letter's region (northern South China Sea, 20.75-22.25 N, 118.5-120 E).

ROMS conventions: the usual names, dims and attributes, an Arakawa C grid, Vtransform 2 / Vstretching 4,
int16 packing with scale_factor/add_offset and _FillValue on land. The flow has the region's character:
a Kuroshio-intrusion loop jet, a westward-drifting anticyclonic eddy (both surface-intensified), barotropic
M2 and K1 tides, a logarithmic bottom boundary layer, and w from the kinematic bottom condition plus an
M2 internal tide. Horizontal velocities come from a stream function on psi points, so the C-grid
divergence of (u, v) is zero to round-off. Deterministic for a seed.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import netCDF4
import numpy as np
from scipy.special import erf

from auv_torchrl.ocean.grid import EARTH_RADIUS_M
from auv_torchrl.ocean.vertical import s_levels, stretching, z_levels

LON = (118.5, 120.0)
LAT = (20.75, 22.25)
MEAN_DEPTH, MAX_DEPTH = 2495.88, 3650.54  # the letter's figures (metres)
M2, K1 = 2 * np.pi / (12.4206012 * 3600), 2 * np.pi / (23.9344697 * 3600)
TIME_UNITS = "seconds since 2021-01-01 00:00:00"
LAND_DEPTH = 20.0  # rho points shallower than this are land


def bathymetry(x, y, rng):
    """Shelf slope (shallow NW, deep SE), seamounts and a bank; then an exact affine fit on wet points to
    the letter's mean and max depth. x, y in km from the SW corner. Returns (h, wet)."""
    diag = (x / x.max() - y / y.max() + 1) / 2  # 0 at NW, 1 at SE
    h = 400 + 3000 / (1 + np.exp(-(diag - 0.45) / 0.12))
    for _ in range(4):  # seamounts in the basin
        cx, cy = rng.uniform(0.4, 1.0) * x.max(), rng.uniform(0.0, 0.6) * y.max()
        h -= rng.uniform(400, 1200) * np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / rng.uniform(8, 20) ** 2)
    bx, by = rng.uniform(0.1, 0.3) * x.max(), rng.uniform(0.7, 0.9) * y.max()
    h -= 2500 * np.exp(-((x - bx) ** 2 + (y - by) ** 2) / 10.0**2)  # a bank that breaks the surface
    h += 60 * np.sin(x / 11 + rng.uniform(0, 6)) * np.cos(y / 13 + rng.uniform(0, 6))
    wet = np.ones(h.shape, bool)
    for _ in range(5):
        a = (MAX_DEPTH - MEAN_DEPTH) / (h[wet].max() - h[wet].mean())
        h = MEAN_DEPTH + a * (h - h[wet].mean())
        wet = h >= LAND_DEPTH
    return np.where(wet, h, LAND_DEPTH / 2), wet


class _Flow:
    """Analytic stream function (m^2/s) of the mesoscale flow, its depth decay, and the tides."""

    def __init__(self, rng, xmax, ymax):
        self.loop = (xmax + rng.uniform(40, 70), rng.uniform(0.35, 0.6) * ymax)  # loop centre east of the box
        self.loop_r, self.jet_u, self.jet_w = rng.uniform(95, 120), rng.uniform(0.7, 1.0), 25.0
        self.meander = (
            rng.uniform(8, 15),
            rng.uniform(0, 2 * np.pi),
            2 * np.pi / (rng.uniform(4, 8) * 86400),
        )
        self.eddy = (rng.uniform(0.3, 0.6) * xmax, rng.uniform(0.3, 0.6) * ymax)
        self.eddy_r, self.eddy_u, self.eddy_drift = rng.uniform(30, 45), rng.uniform(0.35, 0.55), -0.08
        self.tides = [  # (omega, major m/s, direction rad, phase)
            (M2, rng.uniform(0.08, 0.14), np.radians(rng.uniform(120, 150)), rng.uniform(0, 2 * np.pi)),
            (K1, rng.uniform(0.12, 0.2), np.radians(rng.uniform(-20, 20)), rng.uniform(0, 2 * np.pi)),
        ]

    def psi(self, x, y, t):
        """Stream function of the loop jet + eddy (x, y km; returns m^2/s; u = -dpsi/dy, v = dpsi/dx)."""
        cx, cy = self.loop
        r, th = np.hypot(x - cx, y - cy), np.arctan2(y - cy, x - cx)
        a, ph, om = self.meander
        rr = self.loop_r + a * np.sin(2 * th + ph + om * t)
        jet = -self.jet_u * self.jet_w * 1e3 * np.sqrt(np.pi) / 2 * erf((r - rr) / self.jet_w)
        ex = self.eddy[0] + self.eddy_drift * t / 1e3
        amp = self.eddy_u * self.eddy_r * 1e3 * np.sqrt(np.e / 2)
        eddy = amp * np.exp(-((x - ex) ** 2 + (y - self.eddy[1]) ** 2) / self.eddy_r**2)
        return jet + eddy

    def tide_uv(self, t):
        u = v = 0.0
        for om, amp, d, ph in self.tides:
            c, s = np.cos(om * t + ph), 0.3 * np.sin(om * t + ph)
            u += amp * (np.cos(d) * c - np.sin(d) * s)
            v += amp * (np.sin(d) * c + np.cos(d) * s)
        return u, v


def _shear(z):
    return 0.15 + 0.85 * np.exp(z / 600.0)


def _bbl(hab, delta=30.0, z0=0.05):
    return np.clip(np.log1p(np.maximum(hab, 0) / z0) / np.log1p(delta / z0), 0.0, 1.0)


def generate(seed: int = 0, days: float = 2.0, nx: int = 40, ny: int = 40, n: int = 10) -> dict:
    """All variables of the synthetic file as numpy arrays (float64, NaN on land)."""
    rng = np.random.default_rng(seed)
    lon = np.linspace(*LON, nx)
    lat = np.linspace(*LAT, ny)
    lon_r, lat_r = np.meshgrid(lon, lat)
    kx = EARTH_RADIUS_M * np.cos(np.radians(np.mean(LAT))) * np.pi / 180 / 1e3  # km per degree lon
    ky = EARTH_RADIUS_M * np.pi / 180 / 1e3
    xk, yk = (lon_r - LON[0]) * kx, (lat_r - LAT[0]) * ky
    dx, dy = (lon[1] - lon[0]) * kx * 1e3, (lat[1] - lat[0]) * ky * 1e3  # metres
    h, wet = bathymetry(xk, yk, rng)
    mask_u = wet[:, :-1] & wet[:, 1:]
    mask_v = wet[:-1, :] & wet[1:, :]
    # psi points (corners) on an extended ring so every u/v point has both neighbours
    xp = np.concatenate([[xk[0, 0] - dx / 2e3], (xk[0, :-1] + xk[0, 1:]) / 2, [xk[0, -1] + dx / 2e3]])
    yp = np.concatenate([[yk[0, 0] - dy / 2e3], (yk[:-1, 0] + yk[1:, 0]) / 2, [yk[-1, 0] + dy / 2e3]])
    xpp, ypp = np.meshgrid(xp, yp)
    flow = _Flow(rng, xk.max(), yk.max())
    s_r, s_w = s_levels(n, "rho"), s_levels(n, "w")
    theta_s, theta_b, hc = 6.0, 3.0, 250.0
    cs_r, cs_w = stretching(4, s_r, theta_s, theta_b), stretching(4, s_w, theta_s, theta_b)
    times = np.arange(0, int(round(days * 24)) + 1) * 3600.0
    gy, gx = np.gradient(h, dy, dx)
    nt = times.size
    u = np.empty((nt, n, ny, nx - 1))
    v = np.empty((nt, n, ny - 1, nx))
    w = np.empty((nt, n + 1, ny, nx))
    zeta = np.empty((nt, ny, nx))
    hu, hv = (h[:, :-1] + h[:, 1:]) / 2, (h[:-1, :] + h[1:, :]) / 2
    for k, t in enumerate(times):
        zeta[k] = 0.4 * np.cos(M2 * t - xk / 400.0 + flow.tides[0][3]) + 0.35 * np.cos(K1 * t - xk / 900.0)
        zeta[k] = np.where(wet, zeta[k], 0.0)
        ps = flow.psi(xpp, ypp, t)
        um = -(ps[1:, 1:-1] - ps[:-1, 1:-1]) / dy  # [ny, nx-1]
        vm = (ps[1:-1, 1:] - ps[1:-1, :-1]) / dx  # [ny-1, nx]
        tu, tv = flow.tide_uv(t)
        zu = z_levels(2, s_r, cs_r, hc, hu, (zeta[k][:, :-1] + zeta[k][:, 1:]) / 2)
        zv = z_levels(2, s_r, cs_r, hc, hv, (zeta[k][:-1, :] + zeta[k][1:, :]) / 2)
        u[k] = (um * _shear(zu) + tu) * _bbl(zu + hu)
        v[k] = (vm * _shear(zv) + tv) * _bbl(zv + hv)
        # w: kinematic bottom condition w(-h) = -u_b . grad h, fading to 0 at the surface; + M2 internal tide
        zw = z_levels(2, s_w, cs_w, hc, h, zeta[k])
        ub = np.zeros((ny, nx))
        vb = np.zeros((ny, nx))
        ub[:, 1:-1] = (u[k, 0, :, :-1] + u[k, 0, :, 1:]) / 2
        vb[1:-1, :] = (v[k, 0, :-1, :] + v[k, 0, 1:, :]) / 2
        frac = (zeta[k] - zw) / (zeta[k] + h)  # 1 at the bottom, 0 at the surface
        w[k] = -(ub * gx + vb * gy) * frac + 2e-3 * np.sin(np.pi * frac) * np.cos(M2 * t - xk / 60.0)
    u[:, :, ~mask_u] = np.nan
    v[:, :, ~mask_v] = np.nan
    w[:, :, ~wet] = np.nan
    zeta[:, ~wet] = np.nan
    dz_u = np.diff(z_levels(2, s_w, cs_w, hc, hu), axis=0)
    dz_v = np.diff(z_levels(2, s_w, cs_w, hc, hv), axis=0)
    return dict(
        lon_rho=lon_r,
        lat_rho=lat_r,
        h=h,
        mask_rho=wet,
        mask_u=mask_u,
        mask_v=mask_v,
        angle=np.zeros((ny, nx)),
        pm=np.full((ny, nx), 1 / dx),
        pn=np.full((ny, nx), 1 / dy),
        f=2 * 7.2921e-5 * np.sin(np.radians(lat_r)),
        s_rho=s_r,
        s_w=s_w,
        Cs_r=cs_r,
        Cs_w=cs_w,
        theta_s=theta_s,
        theta_b=theta_b,
        hc=hc,
        ocean_time=times,
        u=u,
        v=v,
        w=w,
        zeta=zeta,
        ubar=(u * dz_u).sum(1) / dz_u.sum(0),
        vbar=(v * dz_v).sum(1) / dz_v.sum(0),
    )


_PACK = {"u": 1e-3, "v": 1e-3, "ubar": 1e-3, "vbar": 1e-3, "w": 1e-5, "zeta": 1e-3}
_META = {
    "u": (
        "u-momentum component",
        "meter second-1",
        ("ocean_time", "s_rho", "eta_u", "xi_u"),
        "lon_u lat_u s_rho ocean_time",
    ),
    "v": (
        "v-momentum component",
        "meter second-1",
        ("ocean_time", "s_rho", "eta_v", "xi_v"),
        "lon_v lat_v s_rho ocean_time",
    ),
    "w": (
        "vertical momentum component",
        "meter second-1",
        ("ocean_time", "s_w", "eta_rho", "xi_rho"),
        "lon_rho lat_rho s_w ocean_time",
    ),
    "zeta": ("free-surface", "meter", ("ocean_time", "eta_rho", "xi_rho"), "lon_rho lat_rho ocean_time"),
    "ubar": (
        "vertically integrated u-momentum component",
        "meter second-1",
        ("ocean_time", "eta_u", "xi_u"),
        "lon_u lat_u ocean_time",
    ),
    "vbar": (
        "vertically integrated v-momentum component",
        "meter second-1",
        ("ocean_time", "eta_v", "xi_v"),
        "lon_v lat_v ocean_time",
    ),
}


def write(path, seed: int = 0, days: float = 2.0, **grid) -> Path:
    """Write the synthetic file to path atomically (temp file in the same folder, then rename)."""
    if days <= 0:
        raise ValueError(f"--days must be > 0, got {days}")
    path = Path(path)
    d = generate(seed, days, **grid)
    ny, nx = d["h"].shape
    n = d["s_rho"].size
    fd, tmp = tempfile.mkstemp(
        prefix=f".{path.name}.", suffix=".tmp", dir=path.parent if str(path.parent) else "."
    )
    os.close(fd)
    try:
        with netCDF4.Dataset(tmp, "w", format="NETCDF4") as ds:
            ds.setncatts(
                {
                    "type": "ROMS/TOMS history file",
                    "title": "auv-torchrl synthetic ROMS: northern South China Sea",
                    "Conventions": "CF-1.4",
                    "history": f"auv-ocean synth --seed {seed} --days {days}",
                    "source": "auv_torchrl.ocean.synth (analytic Kuroshio intrusion, eddy, M2/K1 tides)",
                }
            )
            for name, size in (
                ("xi_rho", nx),
                ("xi_u", nx - 1),
                ("xi_v", nx),
                ("xi_psi", nx - 1),
                ("eta_rho", ny),
                ("eta_u", ny),
                ("eta_v", ny - 1),
                ("eta_psi", ny - 1),
                ("s_rho", n),
                ("s_w", n + 1),
                ("ocean_time", None),
            ):
                ds.createDimension(name, size)
            for name, val, long in (
                ("Vtransform", 2, "vertical terrain-following transformation equation"),
                ("Vstretching", 4, "vertical terrain-following stretching function"),
            ):
                ds.createVariable(name, "i4").setncattr("long_name", long)
                ds[name][...] = val
            for name in ("theta_s", "theta_b", "hc"):
                ds.createVariable(name, "f8")[...] = d[name]
            ds.createVariable("Tcline", "f8")[...] = d["hc"]
            for name, dim in (("s_rho", "s_rho"), ("Cs_r", "s_rho"), ("s_w", "s_w"), ("Cs_w", "s_w")):
                ds.createVariable(name, "f8", (dim,))[:] = d[name]
            ds["s_rho"].setncatts(
                {
                    "positive": "up",
                    "standard_name": "ocean_s_coordinate_g2",
                    "formula_terms": "s: s_rho C: Cs_r eta: zeta depth: h depth_c: hc",
                }
            )
            ds["s_w"].setncatts(
                {
                    "positive": "up",
                    "standard_name": "ocean_s_coordinate_g2",
                    "formula_terms": "s: s_w C: Cs_w eta: zeta depth: h depth_c: hc",
                }
            )
            rho = ("eta_rho", "xi_rho")
            lon, lat = d["lon_rho"], d["lat_rho"]
            grids = {
                "rho": (lon, lat, d["mask_rho"]),
                "u": ((lon[:, :-1] + lon[:, 1:]) / 2, lat[:, :-1], d["mask_u"]),
                "v": (lon[:-1], (lat[:-1] + lat[1:]) / 2, d["mask_v"]),
                "psi": (
                    (lon[:-1, :-1] + lon[:-1, 1:]) / 2,
                    (lat[:-1, :-1] + lat[1:, :-1]) / 2,
                    d["mask_u"][:-1] & d["mask_u"][1:],
                ),
            }
            for pt, (lo, la, m) in grids.items():
                dims = (f"eta_{pt}", f"xi_{pt}")
                ds.createVariable(f"lon_{pt}", "f8", dims)[:] = lo
                ds.createVariable(f"lat_{pt}", "f8", dims)[:] = la
                ds.createVariable(f"mask_{pt}", "f8", dims)[:] = m.astype(float)
                ds[f"lon_{pt}"].units, ds[f"lat_{pt}"].units = "degree_east", "degree_north"
                ds[f"mask_{pt}"].setncatts({"flag_values": [0.0, 1.0], "flag_meanings": "land water"})
            for name, units in (
                ("h", "meter"),
                ("angle", "radians"),
                ("pm", "meter-1"),
                ("pn", "meter-1"),
                ("f", "second-1"),
            ):
                var = ds.createVariable(name, "f8", rho)
                var[:] = d[name]
                var.units = units
                var.coordinates = "lon_rho lat_rho"
            ds["angle"].long_name = "angle between XI-axis and EAST"
            ds["h"].long_name = "bathymetry at RHO-points"
            t = ds.createVariable("ocean_time", "f8", ("ocean_time",))
            t.setncatts(
                {"long_name": "time since initialization", "units": TIME_UNITS, "calendar": "gregorian"}
            )
            t[:] = d["ocean_time"]
            for name, (long, units, dims, coords) in _META.items():
                var = ds.createVariable(
                    name, "i2", dims, zlib=True, complevel=9, shuffle=True, fill_value=-32767
                )
                var.setncatts(
                    {
                        "long_name": long,
                        "units": units,
                        "time": "ocean_time",
                        "coordinates": coords,
                        "scale_factor": _PACK[name],
                        "add_offset": 0.0,
                    }
                )
                var.set_auto_maskandscale(False)
                a = d[name] / _PACK[name]
                if np.nanmax(np.abs(a)) > 32000:
                    raise ValueError(f"{name} exceeds its int16 packing range")
                var[:] = np.where(np.isfinite(a), np.rint(np.nan_to_num(a)), -32767).astype(np.int16)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
