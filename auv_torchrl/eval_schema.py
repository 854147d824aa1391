"""The eval JSON's field names and its interval, shared by its writer (auv_torchrl.evaluation) and its reader
(auv-report, which must not import torch). The format: docs/ARCHITECTURE.md."""

TOP_KEYS = ("policy", "intensity", "episodes", "per_agent", "mean_success_rate")
PER_AGENT_KEYS = (
    "success_rate",
    "ci95",
    "collisions",
    "mean_vertical_error",
    "mean_lateral_error",
    "pipe_in_view",
    "mean_steps",
)
# how each AUV's episode ended (exactly one each): the optional "end_reasons" entry, one object per agent
END_REASONS = ("success", "collision", "lost", "timeout")


def wilson_interval(successes: int, n: int) -> tuple[float, float]:
    """Wilson score 95% interval of `successes` in `n` trials (scipy's, no continuity correction); (0, 1)
    when n == 0. ValueError when successes is not in [0, n]."""
    if n <= 0:
        return 0.0, 1.0
    from scipy.stats import binomtest

    ci = binomtest(int(successes), int(n)).proportion_ci(confidence_level=0.95, method="wilson")
    return float(ci.low), float(ci.high)
