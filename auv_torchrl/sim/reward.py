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


def letter_terms(vertical_error: np.ndarray, distance_to_target: np.ndarray, collision: np.ndarray):
    r_d = -0.1 * np.abs(vertical_error)
    r_t = -0.01 * distance_to_target
    r_c = -1.0 * collision.astype(np.float64)
    return r_d, r_t, r_c


class RewardFn:
    def __init__(self, cfg):
        self.preset = cfg.reward
        w = cfg.reward_weights
        self.w_progress, self.w_success, self.w_lost = float(w.progress), float(w.success), float(w.lost)
        self.w_lateral = float(w.lateral)

    def __call__(self, status, prev, live, first) -> np.ndarray:
        r_d, r_t, r_c = letter_terms(
            status["vertical_error"], status["distance_to_target"], status["collision"]
        )
        if first or not prev:
            return np.zeros_like(r_d)
        if self.preset == "paper_literal":
            r = np.clip(r_d + r_t + r_c, 0.0, 1.0)
        else:
            pd, pt, _ = letter_terms(prev["vertical_error"], prev["distance_to_target"], prev["collision"])
            phi = np.clip(r_d + r_t, -1.0, 1.0) - self.w_lateral * np.abs(status["lateral_error"])
            phi_prev = np.clip(pd + pt, -1.0, 1.0) - self.w_lateral * np.abs(prev["lateral_error"])
            r = (phi - phi_prev) + self.w_progress * (status["route_fraction"] - prev["route_fraction"])
            r = (
                r
                + self.w_success * status["success"]
                + (r_c + self.w_lost * (status["collision"] | status["lost"]))
            )
        return np.where(live, r, 0.0)
