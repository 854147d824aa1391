"""The pipeline's route: a smooth horizontal curve on the seabed, and projections onto it (numpy; the
projection, run every control step, compiled with numba).

The route starts at the origin heading east (+x). It is straight except for `n_bends` circular arcs of radius
`bend_radius`, each turning by a signed angle with |angle| in [min_bend, max_bend], centred at evenly spaced
arc lengths with a random jitter. Sampled every `ds` metres.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

DS = 0.5  # sampling step of the centreline, m


class Route:
    """Centreline samples `points` [M, 2], `heading` [M] (rad, from east, counter-clockwise), `s` [M]."""

    def __init__(self, points: np.ndarray, heading: np.ndarray):
        self.points = np.ascontiguousarray(points, dtype=np.float64)
        self.heading = np.ascontiguousarray(heading, dtype=np.float64)
        seg = np.diff(self.points, axis=0)
        self.seg_len = np.linalg.norm(seg, axis=1)
        self.seg_dir = seg / self.seg_len[:, None]
        self.s = np.concatenate([[0.0], np.cumsum(self.seg_len)])
        self.length = float(self.s[-1])

    def point_at(self, s: np.ndarray) -> np.ndarray:
        s = np.clip(np.asarray(s, dtype=np.float64), 0.0, self.length)
        return np.stack(
            [np.interp(s, self.s, self.points[:, 0]), np.interp(s, self.s, self.points[:, 1])], -1
        )

    def heading_at(self, s: np.ndarray) -> np.ndarray:
        s = np.clip(np.asarray(s, dtype=np.float64), 0.0, self.length)
        return np.interp(s, self.s, np.unwrap(self.heading))

    def project(self, xy: np.ndarray):
        """Closest centreline point of each query [K, 2] (the end segments extend as straight lines).

        Returns (s [K] arc length, may be < 0 or > length; lateral [K] signed distance, + left of the route
        direction; tangent heading [K] rad)."""
        xy = np.ascontiguousarray(xy, dtype=np.float64)
        s, lateral, tangent = np.empty(len(xy)), np.empty(len(xy)), np.empty((len(xy), 2))
        _project(xy, self.points, self.seg_dir, self.seg_len, self.s, s, lateral, tangent)
        return s, lateral, np.arctan2(tangent[:, 1], tangent[:, 0])

    def offset_point(self, s: float, offset: float) -> np.ndarray:
        """The point `offset` metres left of the route at arc length s."""
        p = self.point_at(s)
        h = float(self.heading_at(s))
        return p + offset * np.array([-math.sin(h), math.cos(h)])


@njit(cache=True, nogil=True)
def _project(xy, points, seg_dir, seg_len, s_at, s, lateral, tangent):
    """Route.project's loop over the segments, compiled: the first segment with the least squared distance to
    its clamped foot point (np.argmin's choice), the same arithmetic as the numpy form it replaced (tested)."""
    last = len(seg_len) - 1
    for k in range(len(xy)):
        best, jb, tb, r0b, r1b = np.inf, 0, 0.0, 0.0, 0.0
        for j in range(last + 1):
            r0, r1 = xy[k, 0] - points[j, 0], xy[k, 1] - points[j, 1]
            t = r0 * seg_dir[j, 0] + r1 * seg_dir[j, 1]
            if j > 0 and t < 0.0:
                t = 0.0
            elif j < last and t > seg_len[j]:
                t = seg_len[j]
            e0, e1 = r0 - t * seg_dir[j, 0], r1 - t * seg_dir[j, 1]
            d2 = e0 * e0 + e1 * e1
            if d2 < best:
                best, jb, tb, r0b, r1b = d2, j, t, r0, r1
        lateral[k] = seg_dir[jb, 0] * r1b - seg_dir[jb, 1] * r0b
        s[k] = s_at[jb] + tb
        tangent[k] = seg_dir[jb]


def make_route(
    length: float,
    n_bends: int,
    min_bend_deg: float,
    max_bend_deg: float,
    bend_radius: float,
    rng: np.random.Generator,
) -> Route:
    n = max(int(round(length / DS)), 2)
    s = np.linspace(0.0, length, n + 1)
    kappa = np.zeros_like(s)
    spacing = length / (n_bends + 1)
    for k in range(n_bends):
        angle = math.radians(rng.uniform(min_bend_deg, max_bend_deg)) * (1.0 if rng.random() < 0.5 else -1.0)
        centre = spacing * (k + 1) + rng.uniform(-0.2, 0.2) * spacing
        half = 0.5 * bend_radius * abs(angle)
        kappa[(s >= centre - half) & (s < centre + half)] += angle / (2.0 * half) if half > 0 else 0.0
    ds = np.diff(s)
    heading = np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * ds)])
    hm = 0.5 * (heading[1:] + heading[:-1])
    xy = np.concatenate([[[0.0, 0.0]], np.cumsum(np.stack([np.cos(hm) * ds, np.sin(hm) * ds], -1), axis=0)])
    return Route(xy, heading)


def route_extent(
    length: float, n_bends: int, max_bend_deg: float
) -> tuple[tuple[float, float], tuple[float, float]]:
    """A bound on the (x, y) extent of every route these parameters can draw (for the current's box)."""
    turn = min(n_bends * math.radians(max_bend_deg), math.pi)
    if turn <= math.pi / 2:
        return (0.0, length), (-length * math.sin(turn), length * math.sin(turn))
    return (-length, length), (-length, length)
