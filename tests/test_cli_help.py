"""`auv-train --help` and `auv-eval --help`: a short usage with examples (conf/hydra/help/), run as a user
runs them, through the installed console scripts; Hydra's own help stays behind --hydra-help."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

BIN = Path(sys.executable).parent
MAX_LINES = 40
COMMON = ["Config groups", "current: ", "none, roms, tidal, uniform", "--hydra-help", "README.md"]
EXAMPLES = {
    "auv-train": [
        "make train",
        "auv-train -m current.intensity=0.25,0.5,0.75,1.0",
        "auv-train resume=RUN_DIR",
        "auv-train init_from=RUN_DIR",
        "logger: base_logger, csv, tensorboard, wandb",
        'pip install "auv-torchrl[wandb]"',
        "auv-eval policy=checkpoint checkpoint=RUN_DIR",
        "docs/TRAINING.md",
    ],
    "auv-eval": [
        "auv-eval policy=los ",
        "auv-eval policy=random",
        "auv-eval policy=checkpoint checkpoint=RUN_DIR",
        "auv-eval -m policy=los current.intensity=0.25,0.5,0.75,1.0",
        "eval.output=",
        "docs/BASELINES.md",
    ],
}


def _run(prog: str, flag: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "MUJOCO_GL": "egl", "PYOPENGL_PLATFORM": "egl"}
    return subprocess.run(
        [str(BIN / prog), flag], cwd=cwd, env=env, capture_output=True, text=True, timeout=120
    )


@pytest.mark.parametrize("prog", sorted(EXAMPLES))
def test_help_is_a_short_usage_with_examples(prog, tmp_path):
    proc = _run(prog, "--help", tmp_path)
    assert proc.returncode == 0, proc.stderr
    text = proc.stdout
    assert text.startswith(f"{prog}: "), text[:200]
    for needle in [*COMMON, *EXAMPLES[prog], f"Usage: {prog} "]:
        assert needle in text, f"{needle!r} missing from {prog} --help:\n{text}"
    assert len(text.splitlines()) <= MAX_LINES, text
    assert "powered by Hydra" not in text and "== Config ==" not in text  # Hydra's default template
    assert not list(tmp_path.iterdir())  # --help runs nothing: no outputs/ dir


@pytest.mark.parametrize("prog", sorted(EXAMPLES))
def test_hydra_help_still_shows_hydras_flags(prog, tmp_path):
    proc = _run(prog, "--hydra-help", tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "Hydra (1." in proc.stdout and "--multirun" in proc.stdout
