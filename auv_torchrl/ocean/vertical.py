"""ROMS terrain-following s-coordinate: stretching curves (Vstretching 1-4) and depths (Vtransform 1, 2).

Formulas from the ROMS wiki ("Vertical S-coordinate") and ROMS/Utility/set_scoord.F. Depths are z (m, up,
negative below mean sea level).
"""

from __future__ import annotations

import numpy as np


def s_levels(n: int, kind: str) -> np.ndarray:
    """s at rho levels ((k - N - 0.5)/N, k = 1..N) or w levels ((k - N)/N, k = 0..N), bottom first."""
    if kind == "rho":
        return (np.arange(1, n + 1) - n - 0.5) / n
    if kind == "w":
        return (np.arange(0, n + 1) - n) / n
    raise ValueError(f"kind must be 'rho' or 'w', got {kind!r}")


def stretching(vstretching: int, s: np.ndarray, theta_s: float, theta_b: float) -> np.ndarray:
    """The stretching curve C(s) of ROMS's Vstretching = 1, 2, 3 or 4 (C(-1) = -1, C(0) = 0)."""
    s = np.asarray(s, dtype=np.float64)
    if vstretching == 1:  # Song and Haidvogel (1994)
        if theta_s <= 0:
            return s.copy()
        return (1 - theta_b) * np.sinh(theta_s * s) / np.sinh(theta_s) + theta_b * (
            np.tanh(theta_s * (s + 0.5)) / (2 * np.tanh(0.5 * theta_s)) - 0.5
        )
    if vstretching == 2:  # Shchepetkin (2005)
        alfa = beta = 1.0
        if theta_s <= 0:
            return s.copy()
        csur = (1 - np.cosh(theta_s * s)) / (np.cosh(theta_s) - 1)
        if theta_b <= 0:
            return csur
        cbot = -1 + np.sinh(theta_b * (s + 1)) / np.sinh(theta_b)
        weight = (s + 1) ** alfa * (1 + (alfa / beta) * (1 - (s + 1) ** beta))
        return weight * csur + (1 - weight) * cbot
    if vstretching == 3:  # Geyer, for high bottom-boundary-layer resolution
        hscale = 3.0
        cbot = np.log(np.cosh(hscale * (s + 1) ** theta_b)) / np.log(np.cosh(hscale)) - 1
        csur = -np.log(np.cosh(hscale * np.abs(s) ** theta_s)) / np.log(np.cosh(hscale))
        weight = 0.5 * (1 - np.tanh(hscale * (s + 0.5)))
        return weight * cbot + (1 - weight) * csur
    if vstretching == 4:  # Shchepetkin (2010)
        csur = (1 - np.cosh(theta_s * s)) / (np.cosh(theta_s) - 1) if theta_s > 0 else -(s**2)
        if theta_b > 0:
            return (np.exp(theta_b * csur) - 1) / (1 - np.exp(-theta_b))
        return csur
    raise ValueError(f"Vstretching must be 1, 2, 3 or 4, got {vstretching}")


def z_levels(vtransform: int, s: np.ndarray, cs: np.ndarray, hc: float, h, zeta=0.0) -> np.ndarray:
    """z (m) of the levels with coordinates s and curve cs over depth h and free surface zeta.

    s, cs: [K]; h, zeta broadcast to [...]; returns [K, ...]."""
    h = np.asarray(h, dtype=np.float64)
    zeta = np.broadcast_to(np.asarray(zeta, dtype=np.float64), h.shape)
    s = np.asarray(s, dtype=np.float64).reshape((-1,) + (1,) * h.ndim)
    cs = np.asarray(cs, dtype=np.float64).reshape(s.shape)
    if vtransform == 1:
        z0 = hc * s + (h - hc) * cs
        return z0 + zeta * (1 + z0 / h)
    if vtransform == 2:
        z0 = (hc * s + h * cs) / (hc + h)
        return zeta + (zeta + h) * z0
    raise ValueError(f"Vtransform must be 1 or 2, got {vtransform}")
