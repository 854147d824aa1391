"""Reward presets (`env.reward`), per AUV. The letter's terms: r_d = -0.1 |d - d_TH| (vertical distance to the
pipe vs the standoff), r_t = -0.01 d_2 (distance to the target), r_c = -1 on collision.

- `paper_literal`: clip(r_d + r_t + r_c, 0, 1). Every term is <= 0, so this is 0 at every step.
- `shaped` (default): phi = clip(r_d + r_t, -1, 1) - w_lateral |lateral error| used as a potential,
      r = (phi' - phi) + w_progress * (f' - f) + w_success [success] + (r_c + w_lost) [crash/lost]
  with f the route fraction (progress, but negative behind the start: clipped at 0, backing away from the start
  was free, and the first trained AUV1 learned to sit out episodes behind it until the time-out)
  (the lateral term is the letter's r_d turned sideways: without it nothing but the -5 at 6 m says where the
  AUV should be across the pipe, and its neighbours are 3 m away)
  The potential and progress parts telescope over an episode (their sum is at most about
  1 + 6 w_lateral + w_progress whatever the length), so neither stalling nor crashing early pays: only progress, success and not being
  lost change the return. See docs/SIM.md.
A done AUV gets 0.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def letter_terms(vertical_error, distance_to_target, collision):
    """The letter's r_d, r_t, r_c, for arrays or (in the compiled reward) one AUV's scalars."""
    return -0.1 * np.abs(vertical_error), -0.01 * distance_to_target, -1.0 * collision


class RewardFn:
    def __init__(self, cfg):
        self.preset = cfg.reward
        w = cfg.reward_weights
        self.w_progress, self.w_success, self.w_lost = float(w.progress), float(w.success), float(w.lost)
        self.w_lateral = float(w.lateral)

    def __call__(self, status, prev, live, first) -> np.ndarray:
        if first or not prev:
            return np.zeros(len(live))
        out = np.empty(len(live))
        keys = ("vertical_error", "distance_to_target", "lateral_error", "route_fraction")
        _reward(
            *(status[k] for k in keys), status["collision"], status["success"], status["lost"],
            *(prev[k] for k in keys), live,
            self.preset == "paper_literal", self.w_lateral, self.w_progress, self.w_success, self.w_lost, out,
        )  # fmt: skip
        return out


@njit(cache=True, nogil=True)
def _reward(
    vert, dist, lat, frac, coll, success, lost, p_vert, p_dist, p_lat, p_frac, live, literal, w_lateral, w_progress,
    w_success, w_lost, out,
):  # fmt: skip
    """Both presets per AUV, in the numpy form's operations (np.clip's max-then-min included), so the rewards are
    bit-identical to it: out[i] = 0 for a done AUV."""
    for i in range(len(live)):
        r_d, r_t, r_c = letter_terms(vert[i], dist[i], coll[i])
        if literal:
            r = _clip(r_d + r_t + r_c, 0.0, 1.0)
        else:
            phi = _clip(r_d + r_t, -1.0, 1.0) - w_lateral * abs(lat[i])
            pd, pt, _ = letter_terms(p_vert[i], p_dist[i], False)
            phi_prev = _clip(pd + pt, -1.0, 1.0) - w_lateral * abs(p_lat[i])
            r = (phi - phi_prev) + w_progress * (frac[i] - p_frac[i])
            r = (
                r
                + w_success * (1.0 if success[i] else 0.0)
                + (r_c + w_lost * (1.0 if coll[i] or lost[i] else 0.0))
            )
        out[i] = r if live[i] else 0.0


@njit(cache=True, nogil=True)
def _clip(x, lo, hi):
    """np.clip for floats: min(max(x, lo), hi), each keeping its second argument on ties."""
    x = x if x > lo else lo
    return x if x < hi else hi
