"""A wheel built from the repo works outside it: installed into a bare target folder beside the core
dependencies only (no wandb, tensorboard, ray or submitit), auv-eval and make_env compose their configs from
inside the package, run from a folder where the repo is not importable."""

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

import auv_torchrl
from auv_torchrl.config import CONF_DIR

REPO = Path(__file__).resolve().parents[1]
SOURCES = ("pyproject.toml", "setup.py", "README.md", "LICENSE", "auv_torchrl", "conf")
EXTRAS = ("wandb", "tensorboard", "tensorboard_data_server", "ray", "submitit", "hydra_submitit_launcher")
LEFT_OUT = (*EXTRAS, "auv_torchrl", "hydra_joblib_launcher")  # and the editable install's __editable__* files

MAKE_ENV = """
import json, sys
import auv_torchrl
from auv_torchrl import make_env
from auv_torchrl.config import CONF_DIR
from auv_torchrl.errors import ConfigError
from auv_torchrl.ocean import DEFAULT_ROMS_FILE
from auv_torchrl.training.logging import require_backend

env = make_env([])
td = env.reset()
try:
    require_backend("wandb")
    wandb_error = None
except ConfigError as exc:
    wandb_error = str(exc)
print(json.dumps({
    "file": auv_torchrl.__file__, "conf": str(CONF_DIR), "roms": str(DEFAULT_ROMS_FILE),
    "roms_exists": DEFAULT_ROMS_FILE.is_file(), "n_agents": int(env.n_agents), "wandb_error": wandb_error,
    "extras_loaded": sorted(m for m in %r if m in sys.modules),
}))
"""


def _core_deps(dest: Path) -> Path:
    """A folder of links to this venv's packages less LEFT_OUT: the dependencies a plain install brings."""
    site = Path(sysconfig.get_paths()["purelib"])
    dest.mkdir()

    def kept(entry: Path) -> bool:
        name = entry.name.lower().split("-")[0]  # a dist-info's too
        return name not in LEFT_OUT and not name.startswith("__editable__") and entry.suffix != ".pth"

    for entry in site.iterdir():
        if not kept(entry):
            continue
        if entry.name == "hydra_plugins":  # a namespace shared by the launchers: keep the core's only
            (dest / entry.name).mkdir()
            for sub in entry.iterdir():
                if kept(sub):
                    (dest / entry.name / sub.name).symlink_to(sub)
        else:
            (dest / entry.name).symlink_to(entry)
    return dest


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(site, deps, wheel): the wheel built from a copy of the working tree, installed with --target."""
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    src.mkdir()
    for name in SOURCES:
        path = REPO / name
        if path.is_dir():
            shutil.copytree(path, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            shutil.copy2(path, src / name)
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "-q"]
    subprocess.run(
        [*pip, "wheel", "--no-deps", "--no-build-isolation", "-w", str(tmp / "dist"), str(src)],
        check=True,
        timeout=300,
    )
    (wheel,) = (tmp / "dist").glob("auv_torchrl-*.whl")
    site = tmp / "site"
    subprocess.run([*pip, "install", "--no-deps", "--target", str(site), str(wheel)], check=True, timeout=300)
    return site, _core_deps(tmp / "deps"), wheel


def _python(installed, args, cwd):
    """`python -S` (no site: the editable install's finder never loads) on the wheel and the core deps."""
    site, deps, _ = installed
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    env.update(
        PYTHONPATH=f"{site}{os.pathsep}{deps}", MUJOCO_GL="egl", PYOPENGL_PLATFORM="egl", TQDM_DISABLE="1"
    )
    return subprocess.run(
        [sys.executable, "-S", *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300
    )


def test_wheel_holds_the_configs_the_data_and_the_license(installed):
    names = set(zipfile.ZipFile(installed[2]).namelist())
    yaml = {f"auv_torchrl/conf/{p.relative_to(REPO / 'conf')}" for p in (REPO / "conf").rglob("*.yaml")}
    assert yaml and yaml <= names, sorted(yaml - names)
    assert "auv_torchrl/conf/hydra/help/train.yaml" in names
    assert "auv_torchrl/ocean/data/synthetic_scs.nc" in names
    assert {
        f"auv_torchrl/agents/pretrained/{n}" for n in ("policy.pt", "config.yaml", "SOURCE.json")
    } <= names
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    assert not any(n.startswith(("conf/", "tests/", "docs/")) for n in names)
    assert "hydra_plugins/auv_torchrl_launcher/__init__.py" in names  # where Hydra's discovery looks
    assert not any(n.startswith("auv_torchrl/training/launcher") for n in names)  # under that name only


def test_a_multirun_runs_from_the_wheel_through_the_default_launcher(installed, tmp_path):
    """No explicit registration reaches the launcher here: Hydra's own plugin discovery finds it."""
    args = ["-m", "policy=los", "eval.episodes=1", "hydra.sweep.dir=sweep"]
    proc = _python(installed, [str(installed[0] / "bin" / "auv-eval"), *args], tmp_path)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    assert proc.stdout.count("done in") == 1, proc.stdout  # the launcher's line
    (out,) = (tmp_path / "sweep").glob("*/eval.json")
    assert json.loads(out.read_text())["policy"] == "los"


def test_auv_eval_runs_from_the_wheel_outside_the_repo(installed, tmp_path):
    """Right after install, no training: `auv-eval policy=pretrained current.intensity=1.0`, the wheel's script."""
    args = ["policy=pretrained", "current.intensity=1.0", "eval.episodes=1"]
    proc = _python(installed, [str(installed[0] / "bin" / "auv-eval"), *args], tmp_path)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    (out,) = tmp_path.rglob("eval.json")  # in the run dir Hydra made under the working folder
    result = json.loads(out.read_text())
    assert result["policy"] == "pretrained" and result["episodes"] == 1
    assert result["config"]["checkpoint"] == str(installed[0] / "auv_torchrl/agents/pretrained/policy.pt")
    assert len(result["per_agent"]) == 3


def test_auv_train_and_auv_ocean_run_from_the_wheel(installed, tmp_path):
    site = installed[0]
    train = _python(installed, [str(site / "bin" / "auv-train"), "--cfg", "job"], tmp_path)
    assert train.returncode == 0, train.stderr[-4000:]
    assert "total_frames:" in train.stdout and "camera:" in train.stdout
    roms = site / "auv_torchrl" / "ocean" / "data" / "synthetic_scs.nc"
    ocean = _python(installed, [str(site / "bin" / "auv-ocean"), "info", str(roms)], tmp_path)
    assert ocean.returncode == 0, ocean.stderr[-4000:]
    assert "synthetic_scs.nc" in ocean.stdout


def test_make_env_composes_from_the_wheel_without_the_extras(installed, tmp_path):
    site = installed[0]
    proc = _python(installed, ["-c", MAKE_ENV % (EXTRAS,)], tmp_path)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    assert Path(got["file"]).is_relative_to(site), got["file"]  # the wheel's package, not the repo's
    assert Path(got["conf"]) == site / "auv_torchrl" / "conf"
    assert Path(got["roms"]).is_relative_to(site) and got["roms_exists"]
    assert got["n_agents"] == 3
    assert got["extras_loaded"] == []
    assert 'pip install "auv-torchrl[wandb]"' in got["wandb_error"]


def test_editable_install_composes_from_the_repo_conf():
    """`pip install -e .` (make install) maps auv_torchrl.conf onto the repo's conf/ folder."""
    if not Path(auv_torchrl.__file__).resolve().is_relative_to(REPO):
        pytest.skip("auv_torchrl is not this repo's editable install")
    assert CONF_DIR.resolve() == REPO / "conf"
