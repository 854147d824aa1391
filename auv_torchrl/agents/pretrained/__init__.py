"""The policy shipped with the package: three actors in one policy.pt, beside the training config that made
them (config.yaml) and where they come from (SOURCE.json: command, commit, frames, the choice). Evaluate it
with `auv-eval policy=pretrained current.intensity=X`; docs/RESULTS.md has its measured Table 1."""

from __future__ import annotations

import json
from importlib.resources import files
from pathlib import Path

from auv_torchrl.errors import CheckpointError

PRETRAINED_DIR = Path(files("auv_torchrl.agents.pretrained"))


def pretrained_policy() -> Path:
    """The packaged policy.pt (CheckpointError when this install has none)."""
    path = PRETRAINED_DIR / "policy.pt"
    if not path.is_file():
        raise CheckpointError(f"this install ships no pretrained policy ({path} is missing)")
    return path


def pretrained_source() -> dict:
    """SOURCE.json: how the packaged policy was trained and chosen."""
    return json.loads((PRETRAINED_DIR / "SOURCE.json").read_text())
