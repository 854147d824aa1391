"""Suite-wide set-up: off-screen MuJoCo through EGL (Mesa on CPU), and paths to shared test data."""

import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("WANDB_MODE", "offline")

import pytest  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
SHARED_ROMS = REPO.parent / "shared" / "data" / "roms"


@pytest.fixture(scope="session")
def roms_files():
    files = [SHARED_ROMS / "forcing_1.nc", SHARED_ROMS / "forcing_2.nc"]
    missing = [str(f) for f in files if not f.exists()]
    if missing:
        pytest.fail(f"shared ROMS test data missing: {missing} (expected ../shared beside the repo)")
    return files
