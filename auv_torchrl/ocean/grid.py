"""Horizontal geometry: lon/lat <-> local metres, and locating points on a curvilinear rho grid."""

from __future__ import annotations

import numpy as np

EARTH_RADIUS_M = 6_371_000.0


class LocalProjection:
    """Equirectangular tangent projection about (lon0, lat0): x east, y north in metres."""

    def __init__(self, lon0: float, lat0: float):
        self.lon0 = float(lon0)
        self.lat0 = float(lat0)
        self._kx = EARTH_RADIUS_M * np.cos(np.radians(self.lat0)) * np.pi / 180.0
        self._ky = EARTH_RADIUS_M * np.pi / 180.0

    def to_xy(self, lon, lat):
        return (np.asarray(lon) - self.lon0) * self._kx, (np.asarray(lat) - self.lat0) * self._ky

    def to_lonlat(self, x, y):
        return self.lon0 + np.asarray(x) / self._kx, self.lat0 + np.asarray(y) / self._ky


def _bilinear_xy(gx, gy, fi, fj):
    ny, nx = gx.shape
    i = np.clip(np.floor(fi).astype(np.intp), 0, nx - 2)
    j = np.clip(np.floor(fj).astype(np.intp), 0, ny - 2)
    a, b = fi - i, fj - j
    x00, x10, x01, x11 = gx[j, i], gx[j, i + 1], gx[j + 1, i], gx[j + 1, i + 1]
    y00, y10, y01, y11 = gy[j, i], gy[j, i + 1], gy[j + 1, i], gy[j + 1, i + 1]
    x = (1 - a) * (1 - b) * x00 + a * (1 - b) * x10 + (1 - a) * b * x01 + a * b * x11
    y = (1 - a) * (1 - b) * y00 + a * (1 - b) * y10 + (1 - a) * b * y01 + a * b * y11
    dxa = (1 - b) * (x10 - x00) + b * (x11 - x01)
    dxb = (1 - a) * (x01 - x00) + a * (x11 - x10)
    dya = (1 - b) * (y10 - y00) + b * (y11 - y01)
    dyb = (1 - a) * (y01 - y00) + a * (y11 - y10)
    return x, y, dxa, dxb, dya, dyb


def locate(gx: np.ndarray, gy: np.ndarray, x, y, iters: int = 12):
    """Fractional (i along xi, j along eta) indices of points (x, y) on the grid of nodes (gx, gy)[eta, xi]
    by inverting the bilinear map of each cell (Newton). Returns (fi, fj, inside): points outside the
    hull of the nodes come back clipped to the edge with inside False."""
    x = np.atleast_1d(np.asarray(x, dtype=np.float64))
    y = np.atleast_1d(np.asarray(y, dtype=np.float64))
    ny, nx = gx.shape
    # start from the nearest node (chunked brute force)
    flat_x, flat_y = gx.ravel(), gy.ravel()
    start = np.empty(x.size, dtype=np.intp)
    chunk = max(1, int(4e6 // flat_x.size))  # bounded temporary memory on big grids
    for s in range(0, x.size, chunk):
        d = (flat_x[None, :] - x[s : s + chunk, None]) ** 2 + (flat_y[None, :] - y[s : s + chunk, None]) ** 2
        start[s : s + chunk] = np.argmin(d, axis=1)
    fj, fi = np.divmod(start, nx)
    fi, fj = fi.astype(np.float64), fj.astype(np.float64)
    for _ in range(iters):
        px, py, dxa, dxb, dya, dyb = _bilinear_xy(gx, gy, fi, fj)
        det = dxa * dyb - dxb * dya
        det = np.where(np.abs(det) < 1e-12, 1e-12, det)
        rx, ry = x - px, y - py
        da = (dyb * rx - dxb * ry) / det
        db = (-dya * rx + dxa * ry) / det
        fi = np.clip(fi + da, -0.5, nx - 0.5)
        fj = np.clip(fj + db, -0.5, ny - 0.5)
    tol = 1e-6
    inside = (fi >= -tol) & (fi <= nx - 1 + tol) & (fj >= -tol) & (fj <= ny - 1 + tol)
    px, py, *_ = _bilinear_xy(gx, gy, np.clip(fi, 0, nx - 1), np.clip(fj, 0, ny - 1))
    spacing = np.hypot(gx[0, 1] - gx[0, 0], gy[0, 1] - gy[0, 0]) if nx > 1 else 1.0
    inside &= np.hypot(px - x, py - y) <= 1e-3 * spacing + 1e-6
    return np.clip(fi, 0, nx - 1), np.clip(fj, 0, ny - 1), inside


def bilinear(field: np.ndarray, fi: np.ndarray, fj: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of field[..., eta, xi] at fractional indices -> [..., M]."""
    ny, nx = field.shape[-2:]
    i = np.clip(np.floor(fi).astype(np.intp), 0, max(nx - 2, 0))
    j = np.clip(np.floor(fj).astype(np.intp), 0, max(ny - 2, 0))
    a = fi - i
    b = fj - j
    i1 = np.minimum(i + 1, nx - 1)
    j1 = np.minimum(j + 1, ny - 1)
    return (
        (1 - a) * (1 - b) * field[..., j, i]
        + a * (1 - b) * field[..., j, i1]
        + (1 - a) * b * field[..., j1, i]
        + a * b * field[..., j1, i1]
    )
