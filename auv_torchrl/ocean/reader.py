"""ROMS history/average files -> east/north/up velocity anywhere in the wet volume.

One or several files (concatenated along ocean_time, same grid). int16 packing, scale_factor/add_offset and
_FillValue are decoded by netCDF4; land (mask or fill) is 0 m/s. u, v are averaged from the C-grid u/v
points to rho points and rotated by `angle` to east/north; w (m/s, on w levels) stays on its own levels.
Vertical interpolation is linear in z (from the s-coordinate and the time-varying zeta), never in s.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import cftime
import netCDF4
import numpy as np

from auv_torchrl.errors import OceanDataError, OutOfDomainError
from auv_torchrl.ocean.grid import LocalProjection, bilinear, locate
from auv_torchrl.ocean.scoord import filled as _filled
from auv_torchrl.ocean.scoord import read_scoord
from auv_torchrl.ocean.vertical import z_levels

TIME_OUTSIDE = ("error", "clamp", "periodic")
BOTTOM = ("log", "constant")
CACHE_BYTES = 32 * 2**20  # decoded snapshots kept per reader (the whole packaged file fits)


class RomsData:
    """Reader of ROMS output. `sample(t, lon, lat, depth=..|hab=..)` gives [M, 3] (u east, v north, w up)."""

    def __init__(
        self,
        paths,
        time_outside: str = "error",
        bottom: str = "log",
        z0: float = 0.01,
        space_outside: str = "error",
    ):
        if isinstance(paths, (str, Path)):
            paths = [paths]
        self.paths = [Path(p) for p in paths]
        if not self.paths:
            raise OceanDataError("no ROMS file given")
        if time_outside not in TIME_OUTSIDE:
            raise OceanDataError(f"time_outside must be one of {TIME_OUTSIDE}, got {time_outside!r}")
        if bottom not in BOTTOM:
            raise OceanDataError(f"bottom must be one of {BOTTOM}, got {bottom!r}")
        if space_outside not in ("error", "clamp"):
            raise OceanDataError(f"space_outside must be 'error' or 'clamp', got {space_outside!r}")
        self.time_outside, self.bottom, self.z0, self.space_outside = (
            time_outside,
            bottom,
            float(z0),
            space_outside,
        )
        self.name = ", ".join(str(p) for p in self.paths)
        self._ds = [self._open(p) for p in self.paths]
        self._cache: dict[int, tuple] = {}
        try:
            self._read_grid(self._ds[0], self.paths[0])
            self._read_times()
            self.sample_index(0)  # validates the first snapshot (all-NaN velocity, ...)
        except (OSError, RuntimeError, IndexError, KeyError) as e:
            self.close()
            raise OceanDataError(f"{self.name}: cannot read ({e}); is a file truncated or damaged?") from None
        except OceanDataError:
            self.close()
            raise

    # ---- opening and validation ------------------------------------------------------------------
    @staticmethod
    def _open(path: Path):
        if not path.exists():
            raise OceanDataError(f"{path}: no such file")
        try:
            ds = netCDF4.Dataset(path, "r")
        except OSError as e:
            raise OceanDataError(f"{path}: not a readable netCDF file ({e})") from None
        ds.set_auto_maskandscale(True)
        return ds

    def _read_grid(self, ds, path):
        for name in ("u", "v", "h", "ocean_time", "lon_rho", "lat_rho"):
            if name not in ds.variables:
                raise OceanDataError(f"{path}: required ROMS variable {name!r} is missing")
        try:
            self.h = _filled(ds["h"][...])
            self.lon = _filled(ds["lon_rho"][...])
            self.lat = _filled(ds["lat_rho"][...])
        except (OSError, RuntimeError, IndexError) as e:
            raise OceanDataError(f"{path}: cannot read the grid ({e}); is the file truncated?") from None
        if self.h.ndim != 2 or self.lon.shape != self.h.shape or self.lat.shape != self.h.shape:
            raise OceanDataError(f"{path}: h, lon_rho, lat_rho must be 2-D [eta_rho, xi_rho] of one shape")
        ny, nx = self.h.shape
        if ny < 2 or nx < 2:
            raise OceanDataError(f"{path}: the rho grid must be at least 2 x 2, got {ny} x {nx}")
        if not (np.isfinite(self.lon).all() and np.isfinite(self.lat).all()):
            raise OceanDataError(f"{path}: lon_rho/lat_rho contain fill values")
        if np.all(self.lon == 0) and np.all(self.lat == 0) or np.ptp(self.lon) == 0 or np.ptp(self.lat) == 0:
            raise OceanDataError(
                f"{path}: lon_rho/lat_rho are constant (all zero?): the grid has no geography"
            )
        self.mask = (
            _filled(ds["mask_rho"][...]) > 0.5 if "mask_rho" in ds.variables else np.ones((ny, nx), bool)
        )
        self.mask &= np.isfinite(self.h) & (np.nan_to_num(self.h) > 0)
        if not self.mask.any():
            raise OceanDataError(f"{path}: no wet rho point (mask_rho all land)")
        self.angle = _filled(ds["angle"][...]) if "angle" in ds.variables else np.zeros((ny, nx))
        if "angle" not in ds.variables:
            warnings.warn(f"{path}: no 'angle' variable; assuming the grid is not rotated", stacklevel=3)
        self.mask_u = (_filled(ds["mask_u"][...]) > 0.5) if "mask_u" in ds.variables else None
        self.mask_v = (_filled(ds["mask_v"][...]) > 0.5) if "mask_v" in ds.variables else None
        for name, m, shape in (
            ("mask_u", self.mask_u, (ny, nx - 1)),
            ("mask_v", self.mask_v, (ny - 1, nx)),
            ("angle", self.angle, (ny, nx)),
        ):
            if m is not None and m.shape != shape:
                raise OceanDataError(
                    f"{path}: {name} must be {shape} on a C-grid with rho {ny}x{nx}, got {m.shape}"
                )
        u, v = ds["u"], ds["v"]
        if u.ndim != 4 or v.ndim != 4:
            raise OceanDataError(f"{path}: u and v must be 4-D (ocean_time, s_rho, eta, xi)")
        n = u.shape[1]
        if u.shape[2:] != (ny, nx - 1) or v.shape[2:] != (ny - 1, nx) or v.shape[1] != n:
            raise OceanDataError(
                f"{path}: staggered shapes do not fit a C-grid: rho {ny}x{nx} needs u [*, N, {ny}, {nx - 1}] "
                f"and v [*, N, {ny - 1}, {nx}], got u {tuple(u.shape)} and v {tuple(v.shape)}"
            )
        self.n = n
        self.has_w = "w" in ds.variables
        if self.has_w and ds["w"].shape[1:] != (n + 1, ny, nx):
            raise OceanDataError(
                f"{path}: w must be [*, {n + 1}, {ny}, {nx}] (s_w, rho points), got {ds['w'].shape}"
            )
        if not self.has_w:
            warnings.warn(f"{path}: no 'w' variable; vertical velocity is taken as 0", stacklevel=3)
        self.has_zeta = "zeta" in ds.variables
        sc = read_scoord(ds, path, n, float(self.h[self.mask].min()))
        self.vtransform, self.hc, self.s_rho, self.s_w, self.cs_r, self.cs_w = sc
        self.proj = LocalProjection(float(np.mean(self.lon)), float(np.mean(self.lat)))
        self.gx, self.gy = self.proj.to_xy(self.lon, self.lat)

    def _read_times(self):
        t_all, where = [], []
        ref = self._ds[0]["ocean_time"]
        self.time_units = getattr(ref, "units", "seconds since 0001-01-01")
        self.calendar = getattr(ref, "calendar", "standard")
        for f, (ds, path) in enumerate(zip(self._ds, self.paths, strict=True)):
            if f > 0:
                self._check_same_grid(ds, path)
            var = ds["ocean_time"]
            try:
                t = _filled(var[...]).ravel()
            except (OSError, RuntimeError) as e:
                raise OceanDataError(f"{path}: cannot read ocean_time ({e})") from None
            units = getattr(var, "units", self.time_units)
            if units != self.time_units:
                try:
                    dates = cftime.num2date(t, units, getattr(var, "calendar", self.calendar))
                    t = np.asarray(cftime.date2num(dates, self.time_units, self.calendar), dtype=np.float64)
                except (ValueError, TypeError) as e:
                    raise OceanDataError(
                        f"{path}: ocean_time units {units!r} cannot be converted ({e})"
                    ) from None
            if t.size == 0 or not np.isfinite(t).all():
                raise OceanDataError(f"{path}: ocean_time is empty or has fill values")
            if "seconds" not in self.time_units.split(" since")[0]:
                scale = {"days": 86400.0, "hours": 3600.0, "minutes": 60.0}.get(self.time_units.split()[0])
                if scale is None:
                    raise OceanDataError(f"{path}: ocean_time units {self.time_units!r} not understood")
                t = t * scale
            t_all.append(t)
            where += [(f, k) for k in range(t.size)]
        self.time = np.concatenate(t_all)
        if np.any(np.diff(self.time) <= 0):
            raise OceanDataError(f"{self.name}: ocean_time is not strictly increasing (files out of order?)")
        self._where = where

    def _check_same_grid(self, ds, path):
        for name in ("h", "lon_rho", "lat_rho"):
            if name not in ds.variables or ds[name].shape != self.h.shape:
                raise OceanDataError(f"{path}: grid differs from {self.paths[0]} ({name})")
        if not np.allclose(_filled(ds["h"][...]), self.h, equal_nan=True):
            raise OceanDataError(f"{path}: bathymetry h differs from {self.paths[0]}")
        for name in ("u", "v"):
            if name not in ds.variables or ds[name].shape[1:] != self._ds[0][name].shape[1:]:
                raise OceanDataError(
                    f"{path}: variable {name!r} missing or of another shape than in {self.paths[0]}"
                )

    # ---- time ---------------------------------------------------------------------------------------
    @property
    def span(self) -> tuple[float, float]:
        return float(self.time[0]), float(self.time[-1])

    def to_seconds(self, when) -> float:
        """ISO-8601 text or seconds since the file's time reference -> seconds since the reference."""
        if isinstance(when, (int, float, np.floating)):
            return float(when)
        try:
            return float(when)
        except ValueError:
            pass
        import datetime as _dt

        try:
            d = _dt.datetime.fromisoformat(str(when).replace("Z", "+00:00")).replace(tzinfo=None)
        except ValueError:
            raise OutOfDomainError(f"time {when!r} is neither seconds nor ISO-8601") from None
        secs_units = "seconds since " + self.time_units.split("since", 1)[1].strip()
        return float(cftime.date2num(d, secs_units, self.calendar))

    def time_weights(self, t: float) -> list[tuple[int, float]]:
        """[(snapshot index, weight)] for linear interpolation at time t (seconds since reference)."""
        t0, t1 = self.span
        if not (t0 <= t <= t1):
            if self.time_outside == "error":
                raise OutOfDomainError(
                    f"{self.name}: time {t} s is outside the data span [{t0}, {t1}] s ({self.time_units}); "
                    "time_outside=clamp or periodic (current.time_outside, --time-outside) allows it"
                )
            t = min(max(t, t0), t1) if self.time_outside == "clamp" else t0 + (t - t0) % (t1 - t0 or 1.0)
        k = int(np.searchsorted(self.time, t, side="right")) - 1
        if k >= self.time.size - 1:
            return [(self.time.size - 1, 1.0)]
        a = (t - self.time[k]) / (self.time[k + 1] - self.time[k])
        return [(k, 1.0 - a), (k + 1, a)] if a > 0 else [(k, 1.0)]

    # ---- snapshots ----------------------------------------------------------------------------------
    def snapshot(self, it: int):
        """(u_east [N, eta, xi], v_north [N, eta, xi], w [N+1, eta, xi], zeta [eta, xi]) at rho points."""
        if it in self._cache:
            return self._cache[it]
        f, k = self._where[it]
        ds, path = self._ds[f], self.paths[f]
        try:
            u = _filled(ds["u"][k])
            v = _filled(ds["v"][k])
            w = _filled(ds["w"][k]) if self.has_w else np.zeros((self.n + 1,) + self.h.shape)
            zeta = _filled(ds["zeta"][k]) if self.has_zeta else np.zeros(self.h.shape)
        except (OSError, RuntimeError, IndexError) as e:
            raise OceanDataError(f"{path}: cannot read snapshot {k} ({e}); is the file truncated?") from None
        wet_u = self.mask_u if self.mask_u is not None else np.isfinite(u).any(axis=0)
        wet_v = self.mask_v if self.mask_v is not None else np.isfinite(v).any(axis=0)
        if not np.isfinite(u[:, wet_u]).any() or not np.isfinite(v[:, wet_v]).any():
            raise OceanDataError(f"{path}: velocity u/v is all NaN/fill at snapshot {k}")
        u = np.where(wet_u & np.isfinite(u), u, 0.0)
        v = np.where(wet_v & np.isfinite(v), v, 0.0)
        ur = np.empty((self.n,) + self.h.shape)
        ur[:, :, 1:-1] = 0.5 * (u[:, :, :-1] + u[:, :, 1:])
        ur[:, :, 0], ur[:, :, -1] = u[:, :, 0], u[:, :, -1]
        vr = np.empty_like(ur)
        vr[:, 1:-1, :] = 0.5 * (v[:, :-1, :] + v[:, 1:, :])
        vr[:, 0, :], vr[:, -1, :] = v[:, 0, :], v[:, -1, :]
        ca, sa = np.cos(self.angle), np.sin(self.angle)
        ue = np.where(self.mask, ur * ca - vr * sa, 0.0)
        vn = np.where(self.mask, ur * sa + vr * ca, 0.0)
        w = np.where(self.mask & np.isfinite(w), w, 0.0)
        zeta = np.where(np.isfinite(zeta), zeta, 0.0)
        self._cache[it] = out = (ue, vn, w, zeta)
        while len(self._cache) > 1 and len(self._cache) * sum(a.nbytes for a in out) > CACHE_BYTES:
            self._cache.pop(next(iter(self._cache)))  # oldest first
        return out

    def z_rho(self, it: int) -> np.ndarray:
        return z_levels(
            self.vtransform,
            self.s_rho,
            self.cs_r,
            self.hc,
            np.where(self.mask, self.h, 1.0),
            self.snapshot(it)[3],
        )

    def z_w(self, it: int) -> np.ndarray:
        return z_levels(
            self.vtransform,
            self.s_w,
            self.cs_w,
            self.hc,
            np.where(self.mask, self.h, 1.0),
            self.snapshot(it)[3],
        )

    # ---- sampling -----------------------------------------------------------------------------------
    def locate(self, lon, lat, strict_land: bool = True):
        """Fractional rho indices of lon/lat; OutOfDomainError off the grid (unless space_outside=clamp)
        or, with strict_land, when the nearest rho point is land."""
        x, y = self.proj.to_xy(np.atleast_1d(lon), np.atleast_1d(lat))
        fi, fj, inside = locate(self.gx, self.gy, x, y)
        if not inside.all() and self.space_outside == "error":
            bad = int(np.argmin(inside))
            raise OutOfDomainError(
                f"{self.name}: point lon={np.atleast_1d(lon)[bad]:.5f}, lat={np.atleast_1d(lat)[bad]:.5f} is outside "
                f"the ROMS grid (lon {self.lon.min():.4f}..{self.lon.max():.4f}, lat {self.lat.min():.4f}.."
                f"{self.lat.max():.4f}); space_outside=clamp (current.space_outside) allows it"
            )
        if strict_land:
            land = ~self.mask[np.rint(fj).astype(int), np.rint(fi).astype(int)]
            if land.any():
                bad = int(np.argmax(land))
                raise OutOfDomainError(
                    f"{self.name}: point lon={np.atleast_1d(lon)[bad]:.5f}, lat={np.atleast_1d(lat)[bad]:.5f} is on land"
                )
        return fi, fj

    def sample_index(self, it, fi=None, fj=None, z=None, hab=None, strict: bool = True) -> np.ndarray:
        """Velocity at snapshot it, at the columns of fractional rho indices (fi, fj) [M] and either z (m,
        up) or height above the seabed hab (m), each [M] or [L, M] (L heights per column); returns
        [L * M, 3] (l major). strict: a point below the seabed or above the sea surface is an
        OutOfDomainError; otherwise below the seabed is 0 m/s and above the surface is the surface value."""
        ue, vn, w, zeta = self.snapshot(it)
        if fi is None:
            return np.zeros((0, 3))
        fi, fj = np.atleast_1d(fi), np.atleast_1d(fj)
        h = bilinear(np.where(self.mask, self.h, 0.0), fi, fj)
        zt = bilinear(zeta, fi, fj)
        hs = np.maximum(h, 1e-3)
        zr = z_levels(self.vtransform, self.s_rho, self.cs_r, self.hc, hs, zt)  # [N, M]
        zw = z_levels(self.vtransform, self.s_w, self.cs_w, self.hc, hs, zt)  # [N+1, M]
        if z is None:
            z = -h + np.asarray(hab, dtype=np.float64)
        z = np.asarray(z, dtype=np.float64)
        z = np.broadcast_to(z, (z.size // h.size if z.ndim == 2 else 1, h.size))  # [L, M]
        under = z < -h - 1e-9
        if under.any() and strict:
            b = np.unravel_index(np.argmax(under), under.shape)
            raise OutOfDomainError(
                f"{self.name}: depth {-z[b]:.2f} m is below the seabed ({h[b[1]]:.2f} m) there"
            )
        if not strict:
            z = np.minimum(z, zt)
        elif (z > zt + 1e-9).any():
            b = np.unravel_index(np.argmax(z > zt + 1e-9), z.shape)
            raise OutOfDomainError(
                f"{self.name}: depth {-z[b]:.2f} m is above the sea surface ({-zt[b[1]]:.2f} m)"
            )
        out = np.empty(z.shape + (3,))
        cols_u, cols_v = bilinear(ue, fi, fj), bilinear(vn, fi, fj)  # [N, M]
        out[..., 0] = _interp_z(z, zr, cols_u)
        out[..., 1] = _interp_z(z, zr, cols_v)
        out[..., 2] = _interp_z(z, zw, bilinear(w, fi, fj))
        below = z < zr[0]
        if below.any():
            if self.bottom == "log":
                hab_p = np.maximum(z + h, 0.0)
                hab_b = np.maximum(zr[0] + h, 2 * self.z0)
                fac = np.log(np.maximum(hab_p, self.z0) / self.z0) / np.log(hab_b / self.z0)
                fac[hab_p <= self.z0 * (1 + 1e-9)] = 0.0  # no slip below the roughness length
            else:
                fac = np.ones_like(z)
            bottom_u = np.broadcast_to(cols_u[0], z.shape)
            bottom_v = np.broadcast_to(cols_v[0], z.shape)
            out[below, 0] = bottom_u[below] * fac[below]
            out[below, 1] = bottom_v[below] * fac[below]
        out[under] = 0.0
        return out.reshape(-1, 3)

    def sample(self, t, lon, lat, depth=None, hab=None) -> np.ndarray:
        """Velocity [M, 3] at time t (s since reference or ISO-8601), lon/lat (degrees) and depth (m below
        mean sea level, positive down) or height above the seabed hab (m)."""
        fi, fj = self.locate(lon, lat)
        z = None if depth is None else -np.asarray(depth, dtype=np.float64)
        out = 0.0
        for it, wgt in self.time_weights(self.to_seconds(t)):
            out = out + wgt * self.sample_index(it, fi, fj, z=z, hab=hab)
        return out

    def __getstate__(self):  # picklable (worker processes): reopen the files on the other side
        state = self.__dict__.copy()
        state["_ds"], state["_cache"] = None, {}
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._ds = [self._open(p) for p in self.paths]

    def close(self):
        for ds in self._ds:
            if ds.isopen():
                ds.close()


def _interp_z(z: np.ndarray, zl: np.ndarray, val: np.ndarray) -> np.ndarray:
    """Per column m: linear interpolation of val[:, m] on the increasing levels zl[:, m] at the heights
    z[:, m] ([L, M]); constant beyond the first/last level."""
    k = np.clip((zl[None, :, :] <= z[:, None, :]).sum(axis=1) - 1, 0, zl.shape[0] - 2)  # [L, M]
    m = np.arange(z.shape[1])[None, :]
    z0, z1 = zl[k, m], zl[k + 1, m]
    a = np.clip((z - z0) / np.where(z1 > z0, z1 - z0, 1.0), 0.0, 1.0)
    return (1 - a) * val[k, m] + a * val[k + 1, m]
