"""The eval JSON's field names, shared by its writer (auv_torchrl.evaluation) and its reader (auv-report,
which must not import torch). The format: docs/ARCHITECTURE.md."""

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
