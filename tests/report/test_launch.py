"""Sweep launchers and sweep-dir naming compose as documented; the Slurm config is valid YAML."""

from __future__ import annotations

import importlib.util
import subprocess
from pathlib import Path

import pytest
import yaml
from hydra import compose, initialize_config_dir
from hydra.errors import MissingConfigException

from auv_torchrl.config import CONF_DIR, register_configs

REPO = Path(__file__).resolve().parents[2]


def _compose(overrides):
    register_configs()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose("config", overrides=overrides, return_hydra_config=True)


def test_local_parallel_launcher_is_joblib(monkeypatch):
    monkeypatch.setenv("AUV_N_JOBS", "3")
    cfg = _compose(
        ["hydra/launcher=local_parallel", "hydra/output=table1", "current.intensity=0.75", "seed=2"]
    )
    assert cfg.hydra.launcher._target_.endswith("JoblibLauncher")
    assert cfg.hydra.launcher.n_jobs == 3
    assert cfg.hydra.sweep.subdir == "i0.75_s2"
    assert cfg.hydra.sweep.dir.startswith("multirun/table1/")


def test_slurm_config_is_documented_yaml_for_submitit():
    path = CONF_DIR / "hydra" / "launcher" / "slurm.yaml"
    text = path.read_text()
    data = yaml.safe_load(text)
    assert data["defaults"] == ["submitit_slurm", "_self_"]
    for key in ("partition", "timeout_min", "cpus_per_task", "gpus_per_node", "mem_gb", "array_parallelism"):
        assert key in data
    assert 'pip install -e ".[slurm]"' in text
    if importlib.util.find_spec("hydra_plugins.hydra_submitit_launcher") is not None:  # the slurm extra
        assert _compose(["hydra/launcher=slurm"]).hydra.launcher._target_.endswith("SlurmLauncher")
        return
    # without the optional plugin, choosing it names the missing submitit config (no silent fallback)
    with pytest.raises(MissingConfigException, match="submitit_slurm"):
        _compose(["hydra/launcher=slurm"])


@pytest.mark.parametrize("script", ["table1.sh", "robust.sh", "curriculum.sh", "common.sh"])
def test_launch_scripts_parse(script):
    assert subprocess.run(["bash", "-n", str(REPO / "launch" / script)]).returncode == 0


def test_unknown_launcher_is_named(tmp_path):
    r = subprocess.run(
        ["bash", str(REPO / "launch" / "table1.sh")],
        env={
            "PATH": "/usr/bin:/bin",
            "LAUNCHER": "nope",
            "SWEEP_DIR": str(tmp_path / "s"),
            "BIN": str(REPO / ".venv" / "bin"),
        },
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "unknown LAUNCHER=nope" in r.stderr


def test_unknown_select_is_named(tmp_path):
    r = subprocess.run(
        ["bash", str(REPO / "launch" / "table1.sh")],
        env={"PATH": "/usr/bin:/bin", "SELECT": "best", "SWEEP_DIR": str(tmp_path / "s"),
             "BIN": str(REPO / ".venv" / "bin")},
        capture_output=True,
        text=True,
    )  # fmt: skip
    assert r.returncode == 2 and "unknown SELECT=best (0 | 1 | agent)" in r.stderr
    assert not (tmp_path / "s").exists()


def _exits_2_before_anything_runs(tmp_path, script, env, message):
    import sys

    sweep = tmp_path / "s"
    r = subprocess.run(
        ["bash", str(REPO / "launch" / script)],
        env={
            "PATH": "/usr/bin:/bin",
            "SWEEP_DIR": str(sweep),
            "BIN": str(Path(sys.executable).parent),
            **env,
        },
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and message in r.stderr, r.stderr
    assert not sweep.exists()


@pytest.mark.parametrize(
    ("env", "message"),
    [
        ({"INTENSITIES": "0.25,1.0"}, "BASE=0.5 is not among INTENSITIES=0.25,1.0"),
        ({"FRAMES": "1000"}, "FRAMES is not used here; set BASE_FRAMES and STEP_FRAMES"),
        ({"LAUNCHER": "slurm"}, "LAUNCHER=slurm is not supported"),
        ({"BASE_RUN": "/nonexistent/run"}, "BASE_RUN=/nonexistent/run has no policy.pt"),
        ({"BASE_RUN": "/nonexistent/run", "SEEDS": "0,1"}, "BASE_RUN is one run: give one seed"),
        ({"WARM": "0.6"}, "WARM=0.6 must be among INTENSITIES=0.25,0.5,0.75,1.0 without BASE"),
        ({"WARM": "0.5"}, "WARM=0.5 must be among INTENSITIES=0.25,0.5,0.75,1.0 without BASE"),
        ({"WARM": "1.0;0.75"}, "WARM=1.0;0.75 is not a comma-separated list of intensities"),
        ({"POOL": "wide"}, "unknown POOL=wide (chain | all)"),
        ({"POOL": "all"}, "POOL=all needs SELECT=1 or agent"),
    ],
)
def test_curriculum_bad_settings_are_named_before_anything_runs(tmp_path, env, message):
    _exits_2_before_anything_runs(tmp_path, "curriculum.sh", env, message)


@pytest.mark.parametrize(
    ("env", "message"),
    [
        ({"START_INTENSITY": "0.5"}, "START_INTENSITY and START_FRAMES go together"),
        ({"START_FRAMES": "1000"}, "START_INTENSITY and START_FRAMES go together"),
        (
            {"START_INTENSITY": "0.5", "START_FRAMES": "1000"},
            "needs FRAMES (the total) above START_FRAMES=1000",
        ),
        ({"START_INTENSITY": "0.5", "START_FRAMES": "1000", "FRAMES": "1000"}, "above START_FRAMES=1000"),
        ({"START_INTENSITY": "0.5", "START_FRAMES": "1e3", "FRAMES": "2000"}, "above START_FRAMES=1e3"),
        ({"START_INTENSITY": "0.5", "START_FRAMES": "10", "FRAMES": "20", "LAUNCHER": "slurm"}, "slurm"),
        ({"START_MODE": "cold"}, "unknown START_MODE=cold (resume | warm)"),
        ({"START_MODE": "warm", "FRAMES": "20"}, "START_MODE=warm needs both"),
        (
            {"START_MODE": "warm", "START_INTENSITY": "0.5", "START_FRAMES": "10"},
            "FRAMES (each job's frames)",
        ),
        ({"WARMUP_UPDATES": "2000"}, "WARMUP_UPDATES is for START_MODE=warm"),
    ],
)
def test_table1_start_stage_bad_settings_are_named_before_anything_runs(tmp_path, env, message):
    """With RECIPE=plain every START_* setting is as given (RECIPE=per-auv fills them in)."""
    _exits_2_before_anything_runs(tmp_path, "table1.sh", {"RECIPE": "plain", **env}, message)


@pytest.mark.parametrize(
    ("env", "message"),
    [
        ({"RECIPE": "paper"}, "unknown RECIPE=paper (per-auv | plain)"),
        (
            {"START_FRAMES": "1e3"},
            "START_MODE=warm needs START_FRAMES and FRAMES (each job's frames) as integers",
        ),
        (
            {"START_MODE": "resume"},
            "needs FRAMES (the total) above START_FRAMES=240000",
        ),  # the recipe's 100000
    ],
)
def test_table1_per_auv_recipe_bad_settings_are_named_before_anything_runs(tmp_path, env, message):
    _exits_2_before_anything_runs(tmp_path, "table1.sh", {"RECIPE": "per-auv", **env}, message)


def test_table1_default_recipe_is_the_per_auv_procedure(tmp_path):
    """`make sweep` with nothing set fills in the per-AUV recipe: its START_FRAMES=240000 is what the error names."""
    _exits_2_before_anything_runs(tmp_path, "table1.sh", {"START_MODE": "resume"}, "START_FRAMES=240000")


def test_job_config_prefers_the_runs_own_config(tmp_path):
    """A resumed run's config.yaml (rewritten at each start) over its launch's .hydra/config.yaml."""
    import sys

    run = tmp_path / "run"
    (run / ".hydra").mkdir(parents=True)
    (run / ".hydra" / "config.yaml").write_text("seed: 0\ncurrent: {intensity: 0.5}\n")
    field = f'source "{REPO}/launch/common.sh"; job_field "{run}" current.intensity'
    env = {"PATH": "/usr/bin:/bin", "BIN": str(Path(sys.executable).parent)}
    r = subprocess.run(["bash", "-c", field], env=env, capture_output=True, text=True)
    assert r.stdout == "0.5\n", r.stderr
    (run / "config.yaml").write_text("seed: 0\ncurrent: {intensity: 1.0}\n")
    r = subprocess.run(["bash", "-c", field], env=env, capture_output=True, text=True)
    assert r.stdout == "1.0\n", r.stderr


def test_parallel_train_runs_one_job_per_line_even_with_trailing_blanks(tmp_path):
    """`make sweep`'s default launcher: each stdin line is one auv-train job in its own dir. table1.sh ends a
    line with a blank when no extra overrides are given, and xargs -L joins such a line with the next."""
    import sys

    sweep = tmp_path / "sweep"
    lines = "a --cfg job seed=3 \nb --cfg job seed=4 current.intensity=0.75\t\n"
    r = subprocess.run(
        ["bash", "-c", f'source "{REPO}/launch/common.sh"; printf "{lines}" | parallel_train'],
        env={
            "PATH": "/usr/bin:/bin",
            "BIN": str(Path(sys.executable).parent),
            "SWEEP_DIR": str(sweep),
            "AUV_N_JOBS": "2",
            "MUJOCO_GL": "egl",
        },  # fmt: skip
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr + (sweep / "train" / "a.log").read_text()
    for job, seed, intensity in (("a", 3, 0.5), ("b", 4, 0.75)):  # auv-train --cfg job: print and exit
        cfg = yaml.safe_load((sweep / "train" / f"{job}.log").read_text())
        assert cfg["seed"] == seed and cfg["current"]["intensity"] == intensity


def test_eval_all_with_nothing_to_do_succeeds(tmp_path):
    """A rerun whose evaluations all exist hands eval_all no line: nothing runs, nothing fails."""
    import sys

    r = subprocess.run(
        ["bash", "-c", f'source "{REPO}/launch/common.sh"; : | eval_all && echo ok'],
        env={"PATH": "/usr/bin:/bin", "BIN": str(Path(sys.executable).parent)},
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0 and r.stdout == "ok\n" and r.stderr == "", r.stderr


def test_eval_all_failure_names_its_log_in_a_new_folder(tmp_path):
    """eval_all creates each OUT_JSON's folder for its log; a job that cannot be evaluated is named with it."""
    import sys

    job, out = tmp_path / "job", tmp_path / "new" / "deep" / "eval.json"
    job.mkdir()  # no .hydra/config.yaml: not a training run
    r = subprocess.run(
        ["bash", "-c", f'source "{REPO}/launch/common.sh"; echo "{job} 0.5 {out}" | eval_all'],
        env={"PATH": "/usr/bin:/bin", "BIN": str(Path(sys.executable).parent)},
        capture_output=True,
        text=True,
    )
    log = out.with_suffix(".log")
    assert r.returncode != 0 and f"evaluation of {job} at 0.5 m/s failed (see {log})" in r.stderr
    assert "config.yaml" in log.read_text() and not out.exists()


@pytest.mark.parametrize("select", ["1", "agent"])
def test_a_failed_checkpoint_choice_fails_the_caller_and_records_nothing(tmp_path, select):
    """select_checkpoint runs inside $(...), where errexit does not reach: a bad validation result must
    still stop the sweep, not hand on a policy path and record a choice."""
    job = tmp_path / "job"
    (job / "checkpoints" / "checkpoint-000000000100").mkdir(parents=True)
    val = job / "select" / "checkpoint-000000000100"
    val.mkdir(parents=True)
    (val / "policy.pt").write_bytes(b"")
    (val / "validation_i1.0.json").write_text('{"per_agent": []}')  # kept (a rerun), but not an eval result
    script = f'set -euo pipefail; source {REPO}/launch/common.sh; p="$(select_checkpoint {job} 1.0)"; echo "got $p"'
    r = subprocess.run(["bash", "-c", script], env={"PATH": "/usr/bin:/bin", "SELECT": select,
                       "BIN": str(REPO / ".venv" / "bin")}, capture_output=True, text=True)  # fmt: skip
    assert r.returncode != 0 and "got " not in r.stdout, r.stdout + r.stderr
    assert not list((job / "select").glob("chosen*.txt"))
