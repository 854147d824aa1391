"""kind=roms: a ROMS-backed current field, resampled per episode onto a local regular grid for speed.

Mapping (docs/OCEAN.md): a sim point (x, y, z) is the ROMS point anchor + spatial_scale * (x, y) metres
(east, north), at height z above the local seabed (depth_reference=local) or at depth h(anchor) - z
(depth_reference=anchor); sim time t is ROMS time t0 + time_scale * t.

At start_episode the field samples the ROMS data (RomsData.sample_index: destaggered, rotated, z-interpolated
with the bottom rule) on a grid of nodes covering the box plus a margin - regular in x and y, and regular in
ln(z / z0) so the log-law bottom layer is resolved - at every ROMS snapshot inside the window plus its two
ends (each snapshot's node values are kept for later episodes). A query is then one 4-D (time, z, y, x) linear
interpolation, compiled for a few points and numpy for many; outside the node grid the point is clamped to it
(the box is the operating region the simulator declared).
"""

from __future__ import annotations

import bisect
import math
from typing import Any

import numpy as np
from numba import njit

from auv_torchrl.errors import ConfigError, OceanDataError, OutOfDomainError
from auv_torchrl.ocean.field import Box, CurrentField
from auv_torchrl.ocean.grid import LocalProjection
from auv_torchrl.ocean.reader import RomsData

NXY, NZ = 17, 16  # nodes per horizontal axis / vertical
SAMPLES_KEPT = 128  # snapshots sampled on the node grid kept for later episodes (~110 kB each)
MARGIN = 0.1  # of the box span, on each side


class RomsCurrent(CurrentField):
    kind = "roms"

    @classmethod
    def from_config(cls, cfg: Any, box: Box, duration_s: float, **common) -> RomsCurrent:
        """From a complete current config (`ocean.make.current_config`)."""
        from auv_torchrl.ocean.make import DEFAULT_ROMS_FILE

        path = cfg.path
        paths = (
            [DEFAULT_ROMS_FILE] if path in (None, "") else ([path] if isinstance(path, str) else list(path))
        )
        for key, allowed in (
            ("time_outside", ("error", "clamp", "periodic")),
            ("space_outside", ("error", "clamp")),
            ("bottom", ("log", "constant")),
            ("depth_reference", ("local", "anchor")),
        ):
            if cfg[key] not in allowed:
                raise ConfigError(f"current.{key} must be one of {allowed}, got {cfg[key]!r}")
        if float(cfg.direction_deg or 0.0) != 0.0:
            raise ConfigError(
                f"current.direction_deg={cfg.direction_deg} applies to kind=uniform and tidal only: "
                "a ROMS current flows as its file says (in a sum, set it on each component)"
            )
        data = RomsData(
            paths,
            time_outside=cfg.time_outside,
            bottom=cfg.bottom,
            z0=float(cfg.z0),
            space_outside=cfg.space_outside,
        )
        return cls(
            data,
            box,
            duration_s,
            anchor=(float(cfg.anchor_lon), float(cfg.anchor_lat)),
            spatial_scale=float(cfg.spatial_scale),
            time_scale=float(cfg.time_scale),
            start_time=cfg.start_time,
            depth_reference=cfg.depth_reference,
            **common,
        )

    def __init__(
        self,
        data: RomsData,
        box: Box,
        duration_s: float,
        anchor=(119.25, 21.5),
        spatial_scale=100.0,
        time_scale=60.0,
        start_time=None,
        depth_reference="local",
        **common,
    ):
        super().__init__(box, duration_s, **common)
        if spatial_scale <= 0 or time_scale <= 0:
            raise ConfigError(
                f"current.spatial_scale and time_scale must be > 0, got {spatial_scale}, {time_scale}"
            )
        self.data, self.spatial_scale, self.time_scale = data, float(spatial_scale), float(time_scale)
        self.depth_reference = depth_reference
        self.start_time = None if start_time is None else float(start_time)
        self.window_s = self.time_scale * self.duration_s
        t0, t1 = data.span
        if data.time_outside == "error":
            if self.window_s > t1 - t0:
                raise ConfigError(
                    f"{data.name}: an episode spans {self.window_s:.0f} s of ROMS time (time_scale {time_scale} x "
                    f"duration {duration_s} s) but the data span only {t1 - t0:.0f} s; lower current.time_scale "
                    "or set current.time_outside=periodic"
                )
            if self.start_time is not None and not (t0 <= self.start_time <= t1 - self.window_s):
                raise ConfigError(
                    f"{data.name}: current.start_time {self.start_time} s leaves the episode outside the data span "
                    f"[{t0}, {t1}] s"
                )
        try:
            fi, fj = data.locate(anchor[0], anchor[1])
        except OutOfDomainError as e:
            raise ConfigError(f"current.anchor_lon/anchor_lat: {e}") from None
        self.anchor = anchor
        self._proj = LocalProjection(*anchor)
        self.h_anchor = float(_h_at(data, fi, fj)[0])
        self._build_nodes()
        self.t0 = t0 if self.start_time is None else self.start_time

    # ---- resampling --------------------------------------------------------------------------------
    def _build_nodes(self):
        (x0, x1), (y0, y1), (_, z1) = self.box
        mx, my = MARGIN * (x1 - x0) + 1.0, MARGIN * (y1 - y0) + 1.0
        self._xs = np.linspace(x0 - mx, x1 + mx, NXY)
        self._ys = np.linspace(y0 - my, y1 + my, NXY)
        z0 = self.data.z0
        ztop = max(z1 * (1 + MARGIN) + 1.0, 10 * z0)
        self._lz = np.linspace(0.0, math.log(ztop / z0), NZ)  # ln(z / z0) at the nodes
        self._zs = z0 * np.exp(self._lz)
        lon, lat = self._proj.to_lonlat(
            self._xs[None, :] * self.spatial_scale, self._ys[:, None] * self.spatial_scale
        )
        lon, lat = np.broadcast_to(lon, (NXY, NXY)).ravel(), np.broadcast_to(lat, (NXY, NXY)).ravel()
        try:
            fi, fj = self.data.locate(lon, lat, strict_land=False)
        except OutOfDomainError as e:
            raise ConfigError(
                f"the operating box mapped with spatial_scale {self.spatial_scale} leaves the ROMS grid: {e}"
            ) from None
        self._samples: dict[int, np.ndarray] = {}  # snapshot index -> its values at the nodes
        # per (knot, cell) row: trilinear coefficient pairs, filled on first use (_query_few)
        self._pairs = None
        self._fi, self._fj = fi, fj  # node columns (y slowest, then x); heights [NZ, columns]: z slowest
        hab = np.repeat(self._zs[:, None], NXY * NXY, axis=1)
        if self.depth_reference == "anchor":
            hab = hab + (_h_at(self.data, fi, fj) - self.h_anchor)[None, :]
        self._hab = hab
        self._ox, self._oy = self._xs[0], self._ys[0]
        self._ix, self._iy = (
            (NXY - 1) / (self._xs[-1] - self._xs[0]),
            (NXY - 1) / (self._ys[-1] - self._ys[0]),
        )
        self._iz = (NZ - 1) / self._lz[-1]
        self._lnz0 = math.log(z0)
        self._z0 = z0
        self._map = np.array([self._ox, self._oy, self._ix, self._iy, self._iz, self._lnz0, z0])
        self._max = np.array([NXY - 1, NXY - 1, NZ - 1], dtype=np.float64)
        self._strides = np.array([1, NXY, NXY * NXY], dtype=np.intp)
        corners = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)])
        self._bits = corners.astype(bool)
        self._off = corners @ self._strides

    def _draw_episode(self, rng: np.random.Generator) -> None:
        lo, hi = self.data.span
        if self.start_time is not None:
            self.t0 = self.start_time
        elif self.data.time_outside == "error":
            self.t0 = float(rng.uniform(lo, hi - self.window_s))
        else:
            self.t0 = float(rng.uniform(lo, hi))
        self._resample()

    def _knots(self) -> list[float]:
        a, b = self.t0, self.t0 + self.window_s
        lo, hi = self.data.span
        inner = []
        if self.data.time_outside == "periodic" and hi > lo:
            period = hi - lo
            for n in range(int(math.floor((a - lo) / period)), int(math.ceil((b - lo) / period)) + 1):
                inner += [float(t) + n * period for t in self.data.time[:-1]]
        else:
            inner = [float(t) for t in self.data.time]
        return [a] + sorted(t for t in inner if a < t < b) + ([b] if b > a else [])

    def _sample(self, it: int) -> np.ndarray:
        """Snapshot it at the nodes ([NZ * NXY * NXY, 3]); the last SAMPLES_KEPT are kept, since every episode
        window reuses snapshots that earlier ones sampled (the vertical interpolation is most of a reset)."""
        v = self._samples.get(it)
        if v is None:
            if len(self._samples) >= SAMPLES_KEPT:
                del self._samples[next(iter(self._samples))]
            v = self.data.sample_index(it, self._fi, self._fj, hab=self._hab, strict=False)
            self._samples[it] = v
        return v

    def _resample(self):
        knots = self._knots()
        vals = []
        for tk in knots:
            v = 0.0
            for it, wgt in self.data.time_weights(tk):
                v = v + wgt * self._sample(it)
            vals.append(v)
        if len(knots) == 1:
            knots, vals = knots * 2, vals * 2
        self._knot_t = [(t - self.t0) / self.time_scale for t in knots]  # sim seconds
        self._grid = np.concatenate(vals, axis=0)  # [(K * NZ * NY * NX), 3]
        self._tstride = NZ * NXY * NXY
        if not np.isfinite(self._grid).all():
            raise OceanDataError(f"{self.data.name}: non-finite velocity in the operating region")
        rows = (len(knots) - 1) * self._tstride
        if self._pairs is None or len(self._pairs) != rows:
            self._pairs = np.empty((rows, 16, 3))  # 7 MB for 5 knots, reused: a fresh one costs page faults
        self._ready = np.zeros(rows, dtype=np.bool_)  # rows are filled when a query first meets them

    # ---- queries -----------------------------------------------------------------------------------
    def _time(self, t: float) -> tuple[int, float]:
        kt = self._knot_t
        k = bisect.bisect_right(kt, t) - 1
        if k < 0:
            return 0, 0.0
        if k >= len(kt) - 1:
            return len(kt) - 2, 1.0
        return k, (t - kt[k]) / (kt[k + 1] - kt[k])

    def _native(self, t: float, points: np.ndarray) -> np.ndarray:
        return self._interp(t, points, 1.0)

    def _scaled(self, t: float, points: np.ndarray) -> np.ndarray:
        return self._interp(t, points, self.scale)

    def _interp(self, t: float, points: np.ndarray, scale: float) -> np.ndarray:
        """4-D linear interpolation. For a few points (the simulator's 3): one compiled pass over the points
        (`_query_few`); for many, cell weights in numpy and one compiled pass (`_at_times`)."""
        k, ft = self._time(t)
        p = np.ascontiguousarray(points, dtype=np.float64)
        if len(p) > 16:
            return scale * self._interp_many(k, ft, p)
        out = np.empty((len(p), 3))
        _query_few(p, k, (1.0 - ft) * scale, ft * scale, self._map, self._grid, self._pairs, self._ready, out)
        return out

    def _native_at_times(self, times: np.ndarray, points: np.ndarray) -> np.ndarray:
        """[T, P, 3]: the points' cells and weights once, then one compiled pass over times x points (the
        strength quadrature: 24 times x 405 points per episode)."""
        kf = [self._time(float(t)) for t in times]
        return self._at_knots([k for k, _ in kf], [ft for _, ft in kf], points)

    def _at_knots(self, ks, fts, points: np.ndarray) -> np.ndarray:
        w, idx = self._corners(points)
        out = np.empty((len(ks), len(points), 3))
        _at_times(
            self._grid, self._tstride, np.array(ks, dtype=np.intp), np.array(fts, dtype=float), w, idx, out
        )
        return out

    def _corners(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Trilinear weights [N, 8] of each point's cell corners and their node indices [N, 8] at knot 0."""
        q = np.empty((p.shape[0], 3))
        q[:, 0] = (p[:, 0] - self._ox) * self._ix
        q[:, 1] = (p[:, 1] - self._oy) * self._iy
        q[:, 2] = (np.log(np.maximum(p[:, 2], self._z0)) - self._lnz0) * self._iz
        np.clip(q, 0.0, self._max, out=q)
        i = np.minimum(q.astype(np.intp), (self._max - 1).astype(np.intp))
        f = q - i
        w = np.where(self._bits[None], f[:, None, :], 1.0 - f[:, None, :]).prod(axis=2)
        return w, (i @ self._strides)[:, None] + self._off[None, :]

    def _interp_many(self, k: int, ft: float, p: np.ndarray) -> np.ndarray:
        """Vectorised 4-D interpolation at one time (knot k, fraction ft)."""
        return self._at_knots([k], [ft], p)[0]


@njit(cache=True, nogil=True)
def _query_few(points, k, f0, f1, grid_map, grid, pairs, ready, out):
    """out[p] = the field at points[p] ([N, 3] float64): each point's cell and its 16 monomials (1, a, b, c, ab,
    ac, bc, abc at the two times, weighted f0 = (1 - ft) scale and f1 = ft scale), dotted with that cell's
    trilinear coefficient pairs at knots k and k + 1 (`pairs[row]`, [16, 3], filled from the node grid the first
    time a query meets it, `_fill_pair`: an episode meets a few of its ~18k rows). grid_map: (ox, oy, ix, iy, iz,
    ln z0, z0).
    The same operations in the same order as the plain-Python loop this replaced, and the same BLAS dot as its
    numpy matmul, so the simulator's states are bit-identical to that loop's (docs/TRAINING.md, measurements)."""
    ox, oy, ix, iy = grid_map[0], grid_map[1], grid_map[2], grid_map[3]
    iz, lz0, z0 = grid_map[4], grid_map[5], grid_map[6]
    mx, mz, sy = NXY - 1.0, NZ - 1.0, NXY * NXY
    w = np.empty(16)
    for p in range(points.shape[0]):
        qx = (points[p, 0] - ox) * ix
        qx = 0.0 if qx < 0.0 else (mx if qx > mx else qx)
        qy = (points[p, 1] - oy) * iy
        qy = 0.0 if qy < 0.0 else (mx if qy > mx else qy)
        z = points[p, 2]
        qz = (math.log(z if z > z0 else z0) - lz0) * iz
        qz = mz if qz > mz else qz
        i, j, m = int(qx), int(qy), int(qz)  # the last node's cell is padding (zero slopes)
        a, b, c = qx - i, qy - j, qz - m
        ab, ac, bc = a * b, a * c, b * c
        mono = (1.0, a, b, c, ab, ac, bc, ab * c)
        for e in range(8):
            w[e], w[8 + e] = mono[e] * f0, mono[e] * f1
        row = k * NZ * sy + i + NXY * j + sy * m
        if not ready[row]:
            _fill_pair(grid, row, pairs[row])
            ready[row] = True
        np.dot(w, pairs[row], out[p])


@njit(cache=True, nogil=True)
def _at_times(grid, tstride, ks, fts, w, idx, out):
    """out[t, p] = the field at time (knot ks[t], fraction fts[t]) and the point with cell-corner weights w[p]
    ([P, 8]) and node indices idx[p] ([P, 8], knot 0): each corner's value interpolated in time, then summed
    over the corners in order, as the numpy einsum it replaced (tests/ocean: bit-identical)."""
    for t in range(ks.shape[0]):
        b0 = ks[t] * tstride
        b1 = b0 + tstride
        f0, f1 = 1.0 - fts[t], fts[t]
        for p in range(idx.shape[0]):
            for d in range(3):
                acc = 0.0
                for c in range(8):
                    n = idx[p, c]
                    acc += w[p, c] * (f0 * grid[n + b0, d] + f1 * grid[n + b1, d])
                out[t, p, d] = acc


@njit(cache=True, nogil=True)
def _fill_pair(grid, row, out):
    """out [16, 3] = the coefficients of v(a, b, c) = c0 + c1 a + c2 b + c3 c + c4 ab + c5 ac + c6 bc + c7 abc
    (a along x, b along y, c along z) of cell `row` % cells at its knot (out[:8]) and the next (out[8:]), from
    the node values grid [K * NZ * NY * NX, 3] (x fastest, then y, z, knot). A cell at the last node of an
    axis repeats that node (zero slopes), so a point on the far edge needs no special case. Each
    coefficient's operations are in the order of the numpy form this replaced (tests/ocean: bit-identical)."""
    cells = NZ * NXY * NXY
    cell = row % cells
    m, j, i = cell // (NXY * NXY), (cell // NXY) % NXY, cell % NXY
    di, dj, dm = (1 if i < NXY - 1 else 0), (NXY if j < NXY - 1 else 0), (NXY * NXY if m < NZ - 1 else 0)
    for h in range(2):
        n = row + h * cells
        for d in range(3):
            f000, f100, f010, f110 = grid[n, d], grid[n + di, d], grid[n + dj, d], grid[n + dj + di, d]
            f001, f101 = grid[n + dm, d], grid[n + dm + di, d]
            f011, f111 = grid[n + dm + dj, d], grid[n + dm + dj + di, d]
            e = 8 * h
            out[e, d] = f000
            out[e + 1, d] = f100 - f000
            out[e + 2, d] = f010 - f000
            out[e + 3, d] = f001 - f000
            out[e + 4, d] = f110 - f100 - f010 + f000
            out[e + 5, d] = f101 - f100 - f001 + f000
            out[e + 6, d] = f011 - f010 - f001 + f000
            out[e + 7, d] = f111 - f110 - f101 - f011 + f100 + f010 + f001 - f000


def _h_at(data: RomsData, fi, fj) -> np.ndarray:
    from auv_torchrl.ocean.grid import bilinear

    return bilinear(np.where(data.mask, data.h, 0.0), np.atleast_1d(fi), np.atleast_1d(fj))
