"""Current fields the simulator queries: `velocity(t, points[N, 3]) -> [N, 3]` in the sim frame.

Sim frame: metres, x east, y north, z up, origin at the anchor on the seabed; t in seconds from the start of
the episode. A field has a deterministic part (uniform, tidal, ROMS) rescaled so that its *strength* - the
mean horizontal speed over the operating box and the episode's time window - equals `intensity`, plus an
optional zero-mean Ornstein-Uhlenbeck turbulence whose standard deviation is a fraction of `intensity`.
"""

from __future__ import annotations

import math

import numpy as np

from auv_torchrl.errors import ConfigError

Box = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]

# Quadrature of the strength: the midpoint rule on a regular grid of cells over the box and the window.
STRENGTH_NX, STRENGTH_NZ, STRENGTH_NT = 9, 5, 24

M2_PERIOD_S = 12.4206012 * 3600.0
K1_PERIOD_S = 23.9344697 * 3600.0


class OrnsteinUhlenbeck:
    """Gauss-Markov process dx = -(x - mean)/tau dt + sigma sqrt(2/tau) dW, stepped exactly.

    The exact update x' = mean + (x - mean) e^{-dt/tau} + sigma sqrt(1 - e^{-2 dt/tau}) N(0, 1) reverts to
    `mean`, is Gaussian, and has stationary variance sigma^2 whatever dt is (for small dt the noise term
    is sigma sqrt(2 dt / tau) N(0, 1): the sqrt(dt) scaling of Euler-Maruyama).
    """

    def __init__(self, sigma, tau: float, mean=0.0, rng: np.random.Generator | None = None):
        if tau <= 0:
            raise ConfigError(f"Ornstein-Uhlenbeck correlation time must be > 0, got {tau}")
        self.sigma = np.asarray(sigma, dtype=np.float64)
        self.mean = np.broadcast_to(np.asarray(mean, dtype=np.float64), self.sigma.shape).copy()
        self.tau = float(tau)
        self.reset(rng or np.random.default_rng(0))

    def reset(self, rng: np.random.Generator, x0=None) -> None:
        """Re-seed; start from x0, or from a draw of the stationary distribution."""
        self.rng = rng
        if x0 is None:
            self.x = self.mean + self.sigma * rng.standard_normal(self.sigma.shape)
        else:
            self.x = np.broadcast_to(np.asarray(x0, dtype=np.float64), self.sigma.shape).copy()

    def step(self, dt: float) -> np.ndarray:
        if dt > 0:
            a = math.exp(-dt / self.tau)
            b = math.sqrt(max(0.0, 1.0 - a * a))
            self.x = (
                self.mean
                + (self.x - self.mean) * a
                + self.sigma * b * self.rng.standard_normal(self.sigma.shape)
            )
        return self.x


class CurrentField:
    """Base class. Subclasses implement `_native(t, points)` (deterministic, vectorised) and may override
    `_draw_episode(rng)` (e.g. the start time t0 of a ROMS window)."""

    kind = "base"

    def __init__(
        self,
        box: Box,
        duration_s: float,
        intensity: float | None = None,
        intensity_range=None,
        turbulence: float = 0.0,
        turbulence_tau_s: float = 20.0,
        flip_v_prob: float = 0.0,
    ):
        self.box = _check_box(box)
        self.duration_s = float(duration_s)
        if not self.duration_s >= 0:
            raise ConfigError(f"duration_s must be >= 0, got {duration_s}")
        self._intensity_cfg = None if intensity is None else float(intensity)
        self.intensity_range = None if intensity_range is None else _check_range(intensity_range)
        if self._intensity_cfg is not None and self._intensity_cfg < 0:
            raise ConfigError(f"current.intensity must be >= 0 m/s, got {intensity}")
        if turbulence < 0:
            raise ConfigError(f"current.turbulence must be >= 0, got {turbulence}")
        self.turbulence = float(turbulence)
        if not 0.0 <= flip_v_prob <= 1.0:
            raise ConfigError(f"current.flip_v_prob must be in [0, 1], got {flip_v_prob}")
        self.flip_v_prob = float(flip_v_prob)
        self.flip_v = False
        self._ou = OrnsteinUhlenbeck(np.zeros(3), turbulence_tau_s) if turbulence > 0 else None
        self._t_last = 0.0
        self.scale = 1.0
        self.intensity: float | None = self._intensity_cfg

    # ---- episode -------------------------------------------------------------------------------
    def start_episode(self, rng: np.random.Generator) -> None:
        """Draw this episode's intensity (from intensity_range when set), its data window, whether v is
        negated (flip_v_prob), and re-seed the turbulence; then fix `scale` so that `strength()` equals
        `intensity` exactly (a flip leaves the speed as it is)."""
        target = self._intensity_cfg
        if self.intensity_range is not None:
            lo, hi = self.intensity_range
            target = float(rng.uniform(lo, hi))
        self._draw_episode(rng)
        self.scale = 1.0
        native = self.strength()
        if target is None:
            self.intensity = native
        else:
            if native <= 0.0 and target > 0.0:
                raise ConfigError(
                    f"{self.kind} current has zero speed over the operating box; cannot scale it to "
                    f"intensity {target} m/s"
                )
            self.scale = target / native if native > 0 else 0.0
            self.intensity = target
        sub = np.random.default_rng(rng.integers(2**63))
        # drawn only when asked for: with flip_v_prob 0 the episode's draws are what they were before it existed
        self.flip_v = self.flip_v_prob > 0 and bool(rng.random() < self.flip_v_prob)
        if self._ou is not None:
            sigma = self.turbulence * self.intensity
            self._ou.sigma = np.array([sigma, sigma, 0.1 * sigma])
            self._ou.reset(sub)
        self._t_last = 0.0

    def _draw_episode(self, rng: np.random.Generator) -> None:
        pass

    # ---- queries -------------------------------------------------------------------------------
    def velocity(self, t: float, points: np.ndarray) -> np.ndarray:
        """(u east, v north, w up) in m/s at sim time t for points [N, 3] (float64, a new array).

        The turbulence only moves forward in time: a query earlier than the last one sees its state."""
        out = self._scaled(t, points)
        if self._ou is not None:
            if t > self._t_last:
                self._ou.step(t - self._t_last)
                self._t_last = t
            out += self._ou.x
        if self.flip_v:
            out[:, 1] *= -1.0
        return out

    def _native(self, t: float, points: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _scaled(self, t: float, points: np.ndarray) -> np.ndarray:
        out = self._native(t, points)
        if self.scale != 1.0:
            out *= self.scale
        return out

    def strength(self) -> float:
        """Mean horizontal speed of the deterministic part (times `scale`) over the box and the window,
        by the midpoint rule on STRENGTH_NX^2 x STRENGTH_NZ cells x STRENGTH_NT time steps."""
        v = self._native_at_times(strength_times(self.duration_s), strength_points(self.box))  # [T, P, 3]
        return self.scale * float(np.mean(np.hypot(v[..., 0], v[..., 1])))

    def _native_at_times(self, times: np.ndarray, points: np.ndarray) -> np.ndarray:
        """The deterministic part at every (time, point): [T, P, 3]. Subclasses may vectorise it."""
        return np.stack([self._native(float(t), points) for t in times])


def strength_points(box: Box) -> np.ndarray:
    (x0, x1), (y0, y1), (z0, z1) = box
    g = np.meshgrid(
        _mid(x0, x1, STRENGTH_NX), _mid(y0, y1, STRENGTH_NX), _mid(z0, z1, STRENGTH_NZ), indexing="ij"
    )
    return np.stack([a.ravel() for a in g], axis=1)


def strength_times(duration_s: float) -> np.ndarray:
    return _mid(0.0, duration_s, STRENGTH_NT) if duration_s > 0 else np.zeros(1)


def _mid(lo: float, hi: float, n: int) -> np.ndarray:
    return lo + (hi - lo) * (np.arange(n) + 0.5) / n


class ZeroCurrent(CurrentField):
    """kind=none: still water (plus turbulence if asked for, which then has zero strength)."""

    kind = "none"

    def __init__(self, box: Box, duration_s: float, **kw):
        kw.pop("intensity", None)
        kw.pop("intensity_range", None)
        super().__init__(box, duration_s, intensity=0.0, **kw)

    def start_episode(self, rng: np.random.Generator) -> None:
        self.scale = 1.0
        self.intensity = 0.0
        self._t_last = 0.0

    def _native(self, t, points):
        return np.zeros((len(points), 3))

    def velocity(self, t, points):
        return np.zeros((len(points), 3))


class UniformCurrent(CurrentField):
    """kind=uniform: the same horizontal velocity everywhere, flowing towards direction_deg (from east,
    counter-clockwise); its speed is the intensity."""

    kind = "uniform"

    def __init__(self, box: Box, duration_s: float, direction_deg: float = 0.0, **kw):
        super().__init__(box, duration_s, **kw)
        if self._intensity_cfg is None and self.intensity_range is None:
            raise ConfigError("kind=uniform needs current.intensity (m/s) or current.intensity_range")
        a = math.radians(direction_deg)
        self._unit = np.array([math.cos(a), math.sin(a), 0.0])

    def _native(self, t, points):
        return np.tile(self._unit, (len(points), 1))


class TidalCurrent(CurrentField):
    """kind=tidal: spatially uniform M2 + K1 tidal ellipses (major axis along direction_deg, minor/major
    0.3, equal major amplitudes); periods are real tidal periods divided by time_scale."""

    kind = "tidal"

    def __init__(self, box: Box, duration_s: float, direction_deg=0.0, time_scale=60.0, phase_deg=0.0, **kw):
        super().__init__(box, duration_s, **kw)
        if self._intensity_cfg is None and self.intensity_range is None:
            raise ConfigError("kind=tidal needs current.intensity (m/s) or current.intensity_range")
        if time_scale <= 0:
            raise ConfigError(f"current.time_scale must be > 0, got {time_scale}")
        a = math.radians(direction_deg)
        self._major = np.array([math.cos(a), math.sin(a), 0.0])
        self._minor = np.array([-math.sin(a), math.cos(a), 0.0]) * 0.3
        self._omegas = [2 * math.pi * time_scale / M2_PERIOD_S, 2 * math.pi * time_scale / K1_PERIOD_S]
        self._phase0 = math.radians(phase_deg)
        self._phases = [self._phase0, self._phase0]

    def _draw_episode(self, rng):
        self._phases = [float(p) for p in rng.uniform(0, 2 * math.pi, 2)]

    def _native(self, t, points):
        v = np.zeros(3)
        for om, ph in zip(self._omegas, self._phases, strict=True):
            v += self._major * math.cos(om * t + ph) + self._minor * math.sin(om * t + ph)
        return np.tile(v, (len(points), 1))


class SumCurrent(CurrentField):
    """kind=sum: the sum of component fields (each at its own configured intensity, which sets its share),
    rescaled as a whole so the sum's strength equals this field's intensity (None = the plain sum)."""

    kind = "sum"

    def __init__(self, box: Box, duration_s: float, components: list[CurrentField], **kw):
        super().__init__(box, duration_s, **kw)
        if not components:
            raise ConfigError("kind=sum needs a non-empty current.components list")
        self.components = components

    def _draw_episode(self, rng):
        for c in self.components:
            c.start_episode(rng)

    def _native(self, t, points):
        out = self.components[0].velocity(t, points)
        for c in self.components[1:]:
            out += c.velocity(t, points)
        return out


def _check_box(box) -> Box:
    try:
        b = tuple((float(lo), float(hi)) for lo, hi in box)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"box must be ((xmin, xmax), (ymin, ymax), (zmin, zmax)), got {box!r}") from e
    if len(b) != 3 or any(not (lo <= hi) for lo, hi in b):
        raise ConfigError(
            f"box must be ((xmin, xmax), (ymin, ymax), (zmin, zmax)) with min <= max, got {box!r}"
        )
    return b  # type: ignore[return-value]


def _check_range(r) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in r)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"current.intensity_range must be [lo, hi], got {r!r}") from e
    if not (0 <= lo <= hi):
        raise ConfigError(f"current.intensity_range must satisfy 0 <= lo <= hi, got {r!r}")
    return lo, hi
