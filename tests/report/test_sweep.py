"""The Table 1 sweep as a Hydra multirun, end to end at toy size (experiment=smoke): real training in real job
processes, the shared start stage, choice on validation, Table 1 episodes, baselines, auv-report, preemption."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from test_report import md_rows

SMOKE = ["-m", "experiment=smoke", "current.intensity=0.25,1.0", "seed=0"]


def _sweep(tmp_path, sweep, *args, launcher=(), **popen):
    cmd = [sys.executable, "-m", "auv_torchrl.train", *SMOKE, *args, f"hydra.sweep.dir={sweep}", *launcher]
    env = dict(os.environ, MUJOCO_GL="egl", PYOPENGL_PLATFORM="egl", AUV_NO_PROGRESS="1")
    if popen:
        return subprocess.Popen(cmd, cwd=tmp_path, env=env, text=True, **popen)
    r = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    logs = "".join(p.read_text() for p in sorted(Path(sweep).glob("*/job.log")))
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:] + logs[-4000:]
    return r


def _logs(sweep: Path) -> dict[str, str]:
    """Each job's output: JOB/job.log (the default launcher), or submitit's logs."""
    logs = {p.parent.name: p.read_text() for p in sweep.glob("*/job.log")}
    return logs or {p.name: p.read_text() for p in sweep.glob(".submitit/*/*_log.*")}


def _check_table1(sweep: Path, policy: str, label: str | None) -> None:
    for inten in (0.25, 1.0):
        res = json.loads((sweep / f"{policy}_i{inten}_s0" / "eval" / "table1.json").read_text())
        assert (res["intensity"], res["episodes"], res["seed"], res["label"]) == (inten, 3, 0, label)
        assert res["config"]["eval"]["seed_offset"] == 1000000  # the Table 1 episodes, not validation ones
        assert len(res["per_agent"]) == 3


def _check_one_shared_stage(sweep: Path) -> Path:
    stages = [d for d in (sweep / "stages").iterdir() if d.is_dir()]
    assert len(stages) == 1, stages
    stage = json.loads((stages[0] / "stage.json").read_text())
    logs = _logs(sweep)
    built = [name for name, text in logs.items() if "auv-train: start stage in" in text]
    assert len(built) == 1, logs  # asked for by both jobs at once, trained by one
    for inten in (0.25, 1.0):
        job = sweep / f"sac_i{inten}_s0"
        cfg = (job / "config.yaml").read_text()
        assert f"init_from: {stage['start']}" in cfg  # both warm-start from the stage's chosen checkpoint
        chosen = json.loads((job / "chosen" / "chosen.json").read_text())
        assert len(chosen["candidates"]) == 4  # the stage's 2 kept checkpoints and the job's 2
    return stages[0]


def test_smoke_sweep_end_to_end_with_baselines_report_and_a_rerun(tmp_path):
    sweep = tmp_path / "smoke"
    r = _sweep(tmp_path, sweep, "recipe.policy=sac,los")  # the baseline: jobs of the same multirun
    assert r.stdout.count("done in") == 4, r.stdout
    _check_table1(sweep, "sac", "sac-smoke")
    _check_one_shared_stage(sweep)
    _check_table1(sweep, "los", None)  # auv-report names it by its policy

    before = {p: p.stat().st_mtime_ns for p in sweep.glob("*/eval/table1.json")}
    _sweep(tmp_path, sweep)  # the same command again: every job finished, none rerun
    assert {p: p.stat().st_mtime_ns for p in sweep.glob("*/eval/table1.json")} == before
    for name in ("sac_i0.25_s0", "sac_i1.0_s0"):
        assert _logs(sweep)[name].count("the job is finished") == 1

    rep = subprocess.run([sys.executable, "-m", "auv_torchrl.report.cli", str(sweep)], capture_output=True,
                         text=True, timeout=300)  # fmt: skip
    assert rep.returncode == 0, rep.stderr
    md = (sweep / "report" / "report.md").read_text()
    assert {"sac-smoke", "los"} <= set(md_rows(md, "Average success")), md


# experiment=robust at toy size: the start stage, the warm run at 1 m/s, each AUV's actor chosen over two
# intensities, the composed policy evaluated at each
ROBUST = [
    "experiment=robust", "seed=0", "env.camera.size=16", "env.max_steps=40", "collector.frames_per_batch=100",
    "collector.num_workers=1", "buffer.size=1000", "algo.batch_size=32", "algo.init_random_frames=100",
    "algo.updates_per_batch=2", "eval.every_frames=100", "eval.episodes=1", "checkpoint.every_frames=100",
    "recipe.start_frames=300", "recipe.warm_frames=200", "recipe.warmup_updates=4", "recipe.keep=2",
    "recipe.val_episodes=2", "recipe.episodes=2", "recipe.eval_workers=1", "recipe.val_intensities=[0.25,1.0]",
    "recipe.eval_intensities=[0.25,1.0]",
]  # fmt: skip


@pytest.mark.slow
def test_robust_job_chooses_each_auvs_actor_over_intensities_and_evaluates_it_at_each(tmp_path):
    job = tmp_path / "robust"
    cmd = [sys.executable, "-m", "auv_torchrl.train", *ROBUST, f"hydra.run.dir={job}"]
    env = dict(os.environ, MUJOCO_GL="egl", PYOPENGL_PLATFORM="egl", AUV_NO_PROGRESS="1")
    r = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    val = sorted(job.glob("select/checkpoint-*/validation_i*.json"))
    assert [(p.parent.name[-3:], p.name) for p in val] == [
        (f, f"validation_i{x}.json") for f in ("100", "200") for x in (0.25, 1.0)
    ]  # the warm run's 2 kept checkpoints, each at both intensities
    staged = sorted(p.name for p in job.glob("select/stage-*_i*.json"))
    assert staged == [f"stage-checkpoint-{f:012d}_i{x}.json" for f in (200, 300) for x in (0.25, 1.0)]
    chosen = json.loads((job / "chosen" / "chosen.json").read_text())
    assert len(chosen["candidates"]) == 4 and len(chosen["agents"]) == 3  # each candidate over both currents
    for inten in (0.25, 1.0):
        res = json.loads((job / "eval" / f"table1_i{inten}.json").read_text())
        assert (res["intensity"], res["episodes"], res["label"]) == (inten, 2, "sac-robust")
        assert res["config"]["checkpoint"] == str(job / "chosen")  # the composed policy
    assert "over 2 Table 1 episodes at 0.25 m/s" in r.stdout and "at 1.0 m/s" in r.stdout
    r2 = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert r2.returncode == 0 and "the job is finished" in r2.stdout, r2.stdout[-2000:] + r2.stderr[-2000:]


@pytest.mark.slow
def test_sigterm_checkpoints_the_running_job_and_the_rerun_resumes_it(tmp_path):
    sweep = tmp_path / "smoke"
    job = sweep / "sac_i1.0_s0"
    # one job at a time: the first finishes first; checkpoints every 300 frames, so the stop is off schedule
    args = ("recipe.warm_frames=2000", "hydra.launcher.n_jobs=1", "checkpoint.every_frames=300")
    proc = _sweep(
        tmp_path, sweep, *args, start_new_session=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    deadline = time.monotonic() + 400
    frames = 0
    while frames < 500 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.5)
        try:
            frames = json.loads((job / "progress.json").read_text())["frames"]
        except (OSError, ValueError):
            pass
    assert frames >= 500, (proc.poll(), _logs(sweep))
    os.killpg(proc.pid, signal.SIGTERM)  # as Slurm and a terminal do: the whole process group
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 1, out + err
    assert "stopped by SIGTERM" in err and "rerun the same command to continue" in err
    stopped = json.loads((job / "progress.json").read_text())["frames"]
    assert 500 <= stopped < 2000
    assert f"stopped by SIGTERM at {stopped} frames" in _logs(sweep)["sac_i1.0_s0"]
    line = next((ln for ln in err.splitlines() if ln.startswith("auv-launcher: #1 ")), err)
    assert line.startswith("auv-launcher: #1 stopped after"), err  # not "exited with code 143"
    assert f"auv-train: stopped by SIGTERM at {stopped} frames; checkpoint" in line
    assert (job / "checkpoints" / f"checkpoint-{stopped:012d}").is_dir()
    assert not (job / "eval" / "table1.json").exists()
    first = sweep / "sac_i0.25_s0" / "eval" / "table1.json"
    done_at = first.stat().st_mtime_ns

    _sweep(tmp_path, sweep, *args)
    progress = json.loads((job / "progress.json").read_text())
    assert progress["resumed_from_frames"] == stopped and progress["frames"] == 2000
    # the stop's checkpoint went once the next scheduled one was there: the candidates of an uninterrupted job
    kept = sorted(p.name for p in (job / "checkpoints").iterdir())
    assert kept == [f"checkpoint-{f:012d}" for f in (1800, 2000)]
    assert first.stat().st_mtime_ns == done_at  # the finished job was not rerun
    assert "the job is finished" in _logs(sweep)["sac_i0.25_s0"]
    _check_table1(sweep, "sac", "sac-smoke")


@pytest.mark.slow
def test_smoke_sweep_through_submitit_local(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher")
    sweep = tmp_path / "smoke"
    _sweep(tmp_path, sweep, launcher=["hydra/launcher=submitit_local", "hydra.launcher.timeout_min=20"])
    _check_table1(sweep, "sac", "sac-smoke")
    _check_one_shared_stage(sweep)
    rep = subprocess.run([sys.executable, "-m", "auv_torchrl.report.cli", str(sweep)], capture_output=True,
                         text=True, timeout=300)  # fmt: skip
    assert rep.returncode == 0, rep.stderr
    assert (sweep / "report" / "report.md").is_file()


@pytest.mark.slow
def test_a_stage_builder_killed_leaves_no_stage_and_the_next_job_resumes_it(tmp_path):
    cmd = [sys.executable, "-m", "auv_torchrl.train", "experiment=smoke", "current.intensity=0.25",
           "recipe.start_frames=3000", f"hydra.run.dir={tmp_path / 'job'}"]  # fmt: skip
    env = dict(os.environ, MUJOCO_GL="egl", PYOPENGL_PLATFORM="egl", AUV_NO_PROGRESS="1")
    proc = subprocess.Popen(cmd, cwd=tmp_path, env=env, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)  # fmt: skip
    stages = tmp_path / "stages"
    deadline = time.monotonic() + 300

    def stage_frames():
        try:
            return max(json.loads(p.read_text())["frames"] for p in stages.glob("*/progress.json"))
        except (OSError, ValueError):  # not there yet, or being replaced
            return 0

    while time.monotonic() < deadline and stage_frames() < 1000:  # of 3000, checkpoints every 100
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)  # no chance to clean up: the lock goes with the process
    proc.wait(timeout=60)
    (stage,) = [d for d in stages.iterdir() if d.is_dir()]
    assert not (stage / "stage.json").exists()  # unfinished: no job may read it
    r = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert f"start stage in {stage} (resumed)" in r.stdout
    assert json.loads((stage / "progress.json").read_text())["resumed_from_frames"] > 0
    assert json.loads((stage / "stage.json").read_text())["start"].startswith(str(stage))
    assert (tmp_path / "job" / "eval" / "table1.json").is_file()


@pytest.mark.slow
def test_sigusr2_under_submitit_checkpoints_requeues_and_the_requeued_job_resumes(tmp_path):
    """Slurm's warning before a time limit, as submitit's local executor handles it the same way."""
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher")
    sweep = tmp_path / "smoke"
    job = sweep / "sac_i1.0_s0"
    cmd = [sys.executable, "-m", "auv_torchrl.train", "-m", "experiment=smoke", "current.intensity=1.0",
           "recipe.warm_frames=2000", "hydra/launcher=submitit_local", f"hydra.sweep.dir={sweep}"]  # fmt: skip
    env = dict(os.environ, MUJOCO_GL="egl", PYOPENGL_PLATFORM="egl", AUV_NO_PROGRESS="1")
    proc = subprocess.Popen(
        cmd, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    deadline, frames = time.monotonic() + 300, 0
    while frames < 500 and time.monotonic() < deadline:
        time.sleep(0.5)
        try:
            frames = json.loads((job / "progress.json").read_text())["frames"]
        except (OSError, ValueError):
            pass
    found = subprocess.run(["pgrep", "-f", f"submitit.core._submit {sweep}"], capture_output=True, text=True)
    os.kill(int(found.stdout.split()[0]), signal.SIGUSR2)  # the job's own process, as Slurm signals it
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, out[-2000:] + err[-3000:]
    logs = "".join(p.read_text() for p in sweep.glob(".submitit/*/*_log.*"))
    assert "Requeued job" in logs and "stopped by SIGUSR2" in logs
    progress = json.loads((job / "progress.json").read_text())
    assert progress["resumed_from_frames"] >= 500 and progress["frames"] == 2000
    assert (job / "eval" / "table1.json").is_file()
