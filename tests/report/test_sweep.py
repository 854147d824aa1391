"""Tiny Table 1, robust and curriculum sweeps, end to end: real training, auv-eval, auv-report (slow)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio
import pytest
import yaml
from test_report import cell_text, md_rows

REPO = Path(__file__).resolve().parents[2]
TINY = [  # a few hundred frames on a short episode: the pipeline runs, nothing is learned
    "collector.num_workers=1",
    "collector.frames_per_batch=50",
    "env.max_steps=20",
    "algo.init_random_frames=50",
    "algo.batch_size=16",
    "buffer.size=1000",
    "checkpoint.save_buffer=false",
    "checkpoint.every_frames=50",  # two kept checkpoints of 100 frames: something for SELECT=1 to choose from
]


def _run(script, tmp_path, **env):
    e = {**os.environ, "BIN": str(Path(sys.executable).parent), "FRAMES": "100", "EPISODES": "2",
         "TRAIN_EVAL_EPISODES": "1", "EVAL_EVERY": "100", "AUV_NO_PROGRESS": "1", **env}  # fmt: skip
    r = subprocess.run(["bash", str(REPO / "launch" / script), *TINY], env=e, capture_output=True, text=True,
                       cwd=tmp_path, timeout=900)  # fmt: skip
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return r


@pytest.mark.slow
def test_tiny_table1_and_robust_sweeps_end_to_end(tmp_path):
    sweep = tmp_path / "table1"
    _run(
        "table1.sh",
        tmp_path,
        RECIPE="plain",  # one run from scratch per intensity
        SWEEP_DIR=str(sweep),
        INTENSITIES="0.25,1.0",
        VIDEO="1",
        SELECT="1",
        VAL_EPISODES="2",
    )
    jobs = sorted(p.name for p in (sweep / "train").iterdir() if p.is_dir())
    assert jobs == ["i0.25_s0", "i1.0_s0"]
    for job in jobs:
        assert (sweep / "train" / job / "policy.pt").is_file()
        assert list((sweep / "train" / job / "eval").glob("step_*.json"))  # the learning curve
        # SELECT=1: each kept checkpoint validated on episodes of its own, the best one evaluated
        sel = sweep / "train" / job / "select"
        vals = {p.parent: json.loads(p.read_text()) for p in sel.glob("checkpoint-*/validation_i*.json")}
        assert len(vals) == 2 and all(v["config"]["eval"]["seed_offset"] == 2_000_000 for v in vals.values())
        best = max(vals, key=lambda p: (vals[p]["mean_success_rate"], p.name))
        assert Path((sel / "chosen.txt").read_text().strip()) == best
        ev = json.loads((sweep / "train" / job / "eval.json").read_text())
        assert (
            ev["config"]["checkpoint"] == str(best / "policy.pt")
            and ev["config"]["eval"]["seed_offset"] == 1_000_000
        )
    # SELECT=agent on the same job: its validation results are kept, each AUV's actor from its own best one
    job = sweep / "train" / "i1.0_s0"
    r = subprocess.run(["bash", "-c", f'source {REPO}/launch/common.sh; select_checkpoint {job} 1.0'],
                       env={**os.environ, "BIN": str(Path(sys.executable).parent), "SELECT": "agent"},
                       capture_output=True, text=True)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert Path(r.stdout.strip()) == job / "select" / "agents" and "launch: evaluation" not in r.stderr
    vals = {
        str(p.parent / "policy.pt"): json.loads(p.read_text())
        for p in (job / "select").glob("checkpoint-*/validation_i1.0.json")
    }
    chosen = json.loads((job / "select" / "agents" / "chosen.json").read_text())
    for i, a in enumerate(chosen["agents"]):
        best = max(
            sorted(vals),
            key=lambda k: (vals[k]["per_agent"][i]["success_rate"], vals[k]["mean_success_rate"]),
        )
        assert a["success_rate"] == vals[best]["per_agent"][i]["success_rate"]
    assert (job / "select" / "agents" / "policy.pt").is_file() and (job / "select" / "chosen.txt").is_file()
    report = sweep / "report"
    assert {"report.md", "table1.png", "trajectories.png", "learning_curve.png", "episode.gif"} <= {
        p.name for p in report.iterdir()
    }
    text = (report / "report.md").read_text()
    rows = md_rows(text, "## sac beside the letter")
    for col, job in ((0, "i0.25_s0"), (6, "i1.0_s0")):
        ev = json.loads((sweep / "train" / job / "eval.json").read_text())
        assert ev["policy"] == "checkpoint" and ev["episodes"] == 2 and ev["route_seeds"] == "held-out"
        for a in range(3):
            k = round(ev["per_agent"][a]["success_rate"] * 2)
            assert rows[f"AUV{a + 1}"][col] == cell_text(k, 2)
    assert [rows[r][2] for r in ("AUV1", "AUV2", "AUV3", "Average")] == ["n/a"] * 4  # 0.5 m/s not run
    for name in ("los", "random"):
        assert f"## {name} (baseline" in text
    frames = iio.imread(report / "episode.gif", index=None)
    assert frames.ndim == 4 and frames.shape[1:] == (240, 320, 3) and len(frames) >= 2

    robust = tmp_path / "robust"
    r = _run("robust.sh", tmp_path, SWEEP_DIR=str(robust), INTENSITIES="0.25,1.0", BASELINES="0", REPORT="0",
             EVAL_JOBS="2", SELECT="agent", VAL_EPISODES="2")  # fmt: skip
    evals = sorted(p.name for p in (robust / "train" / "dr_s0").glob("eval_i*.json"))
    assert evals == ["eval_i0.25.json", "eval_i1.0.json"]
    for inten in ("0.25", "1.0"):  # SELECT=agent: one choice per intensity, on validation episodes there
        sel = robust / "train" / "dr_s0" / "select"
        chosen = json.loads((sel / f"i{inten}" / "agents" / "chosen.json").read_text())
        assert chosen["intensity"] == float(inten) and len(chosen["candidates"]) == 2
        assert all(Path(c).name == f"validation_i{inten}.json" for c in chosen["candidates"])
        ev = json.loads((robust / "train" / "dr_s0" / f"eval_i{inten}.json").read_text())
        assert ev["config"]["checkpoint"] == str(sel / f"i{inten}" / "agents" / "policy.pt")
    for inten in ("0.25", "1.0"):  # two evaluations at once, each logged beside its JSON
        log = (robust / "train" / "dr_s0" / f"eval_i{inten}.log").read_text()
        assert f"policy=checkpoint intensity={inten} episodes=2" in log
        assert f"policy=checkpoint intensity={inten} episodes=2" in r.stdout  # its table, echoed when done
    out = tmp_path / "both"
    r = subprocess.run([str(Path(sys.executable).parent / "auv-report"), str(sweep), str(robust), "--out",
                        str(out)], capture_output=True, text=True)  # fmt: skip
    assert r.returncode == 0, r.stderr
    text = (out / "report.md").read_text()
    assert "## sac-robust (policy, evaluated the same way)" in text
    robust_rows = md_rows(text, "## sac-robust")
    assert robust_rows["Average"][1] == "n/a" and robust_rows["Average"][0] != "n/a"
    lc = iio.imread(out / "learning_curve.png")
    assert lc.shape[1] > lc.shape[0]  # one panel per (policy, intensity): 0.25, 1.0, domain-randomised


@pytest.mark.slow
def test_tiny_table1_with_a_shared_start_stage(tmp_path):
    """START_INTENSITY/START_FRAMES: one start stage per seed, each job resumes a copy at its own intensity and
    trains to FRAMES; every job is then evaluated and reported like any other."""
    import torch

    sweep = tmp_path / "table1"
    r = _run("table1.sh", tmp_path, RECIPE="plain", SWEEP_DIR=str(sweep), INTENSITIES="0.25,1.0",
             START_INTENSITY="0.5", START_FRAMES="50", BASELINES="0")  # fmt: skip
    assert r.stdout.count("start stage of seed 0") == 1
    start = yaml.safe_load((sweep / "start" / "s0" / "config.yaml").read_text())
    assert start["current"]["intensity"] == 0.5 and start["collector"]["total_frames"] == 50
    weights = {}
    for inten in (0.25, 1.0):
        job = sweep / "train" / f"i{inten}_s0"
        cfg = yaml.safe_load((job / "config.yaml").read_text())
        assert cfg["current"]["intensity"] == inten and cfg["collector"]["total_frames"] == 100
        assert cfg["collector"]["start_intensity"] == 0.5 and cfg["collector"]["start_frames"] == 50
        assert json.loads((job / "summary.json").read_text())["frames"] == 100
        assert json.loads((job / "eval.json").read_text())["intensity"] == inten
        weights[inten] = torch.load(job / "policy.pt")["state_dict"]
    assert any(
        (weights[0.25][k] != v).any() for k, v in weights[1.0].items()
    )  # trained apart after the stage
    assert "1.00 m/s" in (sweep / "report" / "report.md").read_text()


@pytest.mark.slow
@pytest.mark.parametrize("launcher", ["local_parallel", "basic"])  # basic: the jobs as one Hydra multirun
def test_tiny_table1_per_auv_recipe_warm_starts_from_a_shared_stage(tmp_path, launcher):
    """RECIPE=per-auv (START_MODE=warm SELECT=agent, the stage at 0.5 m/s; only its sizes made tiny): the
    stage once, each job a warm start from its checkpoint best on validation there, critics first; each job's
    actors chosen per AUV among the stage's and the job's kept checkpoints on validation at the job's intensity."""
    sweep = tmp_path / "table1"
    r = _run("table1.sh", tmp_path, RECIPE="per-auv", SWEEP_DIR=str(sweep), INTENSITIES="0.25,1.0",
             START_FRAMES="100", WARMUP_UPDATES="2", KEEP="2", VAL_EPISODES="2", EVAL_JOBS="2", BASELINES="0",
             LAUNCHER=launcher)  # fmt: skip
    assert r.stdout.count("start stage of seed 0") == 1
    stage = sweep / "start" / "s0"
    cfg = yaml.safe_load((stage / "config.yaml").read_text())
    assert cfg["current"]["intensity"] == 0.5 and cfg["collector"]["total_frames"] == 100
    assert cfg["checkpoint"]["save_buffer"] is False and cfg["checkpoint"]["keep"] == 2
    cks = ("checkpoint-000000000050", "checkpoint-000000000100")
    vals = [stage / "select" / ck / "validation_i0.5.json" for ck in cks]
    res = [json.loads(v.read_text()) for v in vals]
    first = max(range(2), key=lambda c: (res[c]["mean_success_rate"], c))
    assert Path((sweep / "select" / "start_s0" / "chosen.txt").read_text().strip()) == vals[first].parent
    for inten in ("0.25", "1.0"):
        job = sweep / "train" / f"i{inten}_s0"
        cfg = yaml.safe_load((job / "config.yaml").read_text())
        assert cfg["current"]["intensity"] == float(inten) and cfg["collector"]["total_frames"] == 100
        assert Path(cfg["init_from"]) == stage / "checkpoints" / cks[first]
        assert cfg["algo"]["critic_warmup_updates"] == 2 and cfg["collector"]["start_frames"] == 0
        chosen = json.loads((job / "select" / "agents" / "chosen.json").read_text())
        pool = [d / "select" / ck / f"validation_i{inten}.json" for d in (stage, job) for ck in cks]
        assert chosen["candidates"] == [str(v) for v in pool]
        ev = json.loads((job / "eval.json").read_text())
        assert ev["config"]["checkpoint"] == str(job / "select" / "agents" / "policy.pt")
        assert ev["intensity"] == float(inten) and ev["episodes"] == 2
    assert "1.00 m/s" in (sweep / "report" / "report.md").read_text()


@pytest.mark.slow
def test_tiny_curriculum_end_to_end(tmp_path):
    """Base run at 0.5 m/s, then 1.0 and 0.25 warm-started from it; a rerun keeps the stages; BASE_RUN reuses
    a trained run as the base stage."""
    sweep = tmp_path / "cur"
    env = dict(SWEEP_DIR=str(sweep), INTENSITIES="0.25,0.5,1.0", BASE_FRAMES="100", STEP_FRAMES="100",
               FRAMES="", BASELINES="0", EVAL_JOBS="2")  # fmt: skip
    r = _run("curriculum.sh", tmp_path, **env)
    train = sweep / "train"
    assert sorted(p.name for p in train.iterdir() if p.is_dir()) == ["i0.25_s0", "i0.5_s0", "i1.0_s0"]
    cfg = {
        j: yaml.safe_load((train / j / ".hydra" / "config.yaml").read_text())
        for j in ("i0.5_s0", "i1.0_s0", "i0.25_s0")
    }
    assert cfg["i0.5_s0"]["init_from"] is None and cfg["i0.5_s0"]["current"]["intensity"] == 0.5
    for j in ("i1.0_s0", "i0.25_s0"):
        assert Path(cfg[j]["init_from"]) == (train / "i0.5_s0").resolve()
    text = (sweep / "report" / "report.md").read_text()
    rows = md_rows(text, "## sac-curriculum beside the letter")
    for col, j in ((0, "i0.25_s0"), (2, "i0.5_s0"), (6, "i1.0_s0")):
        ev = json.loads((train / j / "eval.json").read_text())
        assert ev["label"] == "sac-curriculum" and ev["episodes"] == 2
        assert rows["AUV1"][col] == cell_text(round(ev["per_agent"][0]["success_rate"] * 2), 2)
    assert rows["Average"][4] == "n/a"  # 0.75 m/s not in this curriculum
    r = _run("curriculum.sh", tmp_path, **env)  # a rerun: every stage kept, nothing trained again
    assert r.stdout.count("done, kept") == 3 and "curriculum: training" not in r.stdout

    again = tmp_path / "again"
    r = _run("curriculum.sh", tmp_path, SWEEP_DIR=str(again), INTENSITIES="0.5,0.75", STEP_FRAMES="100", FRAMES="",
             BASE_RUN=str(train / "i0.5_s0"), BASELINES="0", REPORT="0", EVAL_ARGS="eval.seed_offset=5000")  # fmt: skip
    assert sorted(p.name for p in (again / "train").iterdir() if p.is_dir()) == ["i0.75_s0"]
    step = yaml.safe_load((again / "train" / "i0.75_s0" / ".hydra" / "config.yaml").read_text())
    assert Path(step["init_from"]) == (train / "i0.5_s0").resolve()
    base = json.loads((again / "base_s0" / "eval.json").read_text())
    assert base["intensity"] == 0.5 and base["label"] == "sac-curriculum"
    assert base["config"]["eval"]["seed_offset"] == 5000  # EVAL_ARGS: e.g. validation episodes


@pytest.mark.slow
@pytest.mark.parametrize("pool", ["chain", "all"])
def test_tiny_per_auv_procedure_end_to_end(tmp_path, pool):
    """SELECT=agent WARM=1.0: the base at 0.5 m/s, one warm start at 1.0 from the base's checkpoint best on
    validation, 0.75 m/s without a stage; each cell's actors chosen per AUV among the base's and (at 1.0, or
    everywhere with POOL=all) the stage's kept checkpoints, on validation episodes at that intensity."""
    sweep = tmp_path / "proc"
    _run("curriculum.sh", tmp_path, SWEEP_DIR=str(sweep), INTENSITIES="0.5,0.75,1.0", BASE_FRAMES="100",
         STEP_FRAMES="100", FRAMES="", BASELINES="0", EVAL_JOBS="2", SELECT="agent", WARM="1.0",
         WARMUP_UPDATES="2", KEEP="2", VAL_EPISODES="2", POOL=pool)  # fmt: skip
    train, sel = sweep / "train", sweep / "select"
    assert sorted(p.name for p in train.iterdir() if p.is_dir()) == ["i0.5_s0", "i1.0_s0"]
    base_val = {
        p: json.loads(p.read_text()) for p in (train / "i0.5_s0" / "select").glob("*/validation_i0.5.json")
    }
    start = max(base_val, key=lambda p: (base_val[p]["mean_success_rate"], p.parent.name)).parent
    assert Path((sel / "i0.5_s0" / "chosen.txt").read_text().strip()) == start
    step = yaml.safe_load((train / "i1.0_s0" / ".hydra" / "config.yaml").read_text())
    assert Path(step["init_from"]) == train / "i0.5_s0" / "checkpoints" / start.name
    assert step["algo"]["critic_warmup_updates"] == 2 and step["checkpoint"]["keep"] == 2
    both = ["i0.5_s0", "i1.0_s0"]
    for inten, jobs, out in (
        ("0.5", both if pool == "all" else ["i0.5_s0"], train / "i0.5_s0" / "eval.json"),
        ("0.75", both if pool == "all" else ["i0.5_s0"], sweep / "transfer" / "i0.75_s0" / "eval.json"),
        ("1.0", both, train / "i1.0_s0" / "eval.json"),
    ):
        cell = sel / (f"i{inten}_s0_all" if pool == "all" else f"i{inten}_s0")
        chosen = json.loads((cell / "agents" / "chosen.json").read_text())
        vals = [train / j / "select" / ck / f"validation_i{inten}.json" for j in jobs
                for ck in ("checkpoint-000000000050", "checkpoint-000000000100")]  # fmt: skip
        assert chosen["candidates"] == [str(v) for v in vals] and chosen["seed_offset"] == 2_000_000
        res = [json.loads(v.read_text()) for v in vals]
        for i, a in enumerate(chosen["agents"]):
            best = max(range(len(res)), key=lambda c: (res[c]["per_agent"][i]["success_rate"],
                                                       res[c]["mean_success_rate"], c))  # fmt: skip
            assert a["validation"] == str(vals[best])
        ev = json.loads(out.read_text())
        assert ev["config"]["checkpoint"] == str(cell / "agents" / "policy.pt")
        assert ev["intensity"] == float(inten) and ev["config"]["eval"]["seed_offset"] == 1_000_000
    rows = md_rows((sweep / "report" / "report.md").read_text(), "## sac-curriculum beside the letter")
    ev = json.loads((sweep / "transfer" / "i0.75_s0" / "eval.json").read_text())
    assert rows["AUV2"][4] == cell_text(round(ev["per_agent"][1]["success_rate"] * 2), 2)
