"""auv-report on fixed eval JSON: exact cells and Wilson intervals, figure content, bad input named."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
import yaml
from report_fixtures import LOS, SAC, eval_json, make_sweep, train_cfg, write

from auv_torchrl.errors import ReportError
from auv_torchrl.evaluation import wilson_interval
from auv_torchrl.report import figures
from auv_torchrl.report.cli import main
from auv_torchrl.report.results import collect
from auv_torchrl.report.table import build_tables, wilson

Z = 1.959963984540054


def wilson_by_hand(k, n):
    p = k / n
    d = 1 + Z * Z / n
    c = (p + Z * Z / (2 * n)) / d
    h = Z * math.sqrt(p * (1 - p) / n + Z * Z / (4 * n * n)) / d
    return c - h, c + h


def cell_text(k, n, seed_rates=()):
    lo, hi = wilson_by_hand(k, n)
    s = f"{100 * k / n:.2f}% [{100 * lo:.2f}, {100 * hi:.2f}]"
    if len(seed_rates) > 1:
        s += f" ({len(seed_rates)} seeds: {100 * min(seed_rates):.2f}–{100 * max(seed_rates):.2f})"
    return s


def md_rows(text, heading):
    """The rows of the markdown table under `heading`: {row name: [cells]}."""
    block = text.split(heading, 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in block.splitlines():
        if line.startswith("| ") and not line.startswith("| ---"):
            cells = [c.strip() for c in line.strip("|").split(" | ")]
            rows[cells[0].strip("*")] = cells[1:]
    return rows


@pytest.mark.parametrize("k,n", [(0, 150), (1, 150), (149, 150), (150, 150), (135, 150), (299, 300), (7, 9)])
def test_wilson_matches_the_closed_form_and_the_evaluator(k, n):
    lo, hi = wilson(k, n)
    elo, ehi = wilson_by_hand(k, n)
    assert lo == pytest.approx(max(0.0, elo), abs=1e-12) and hi == pytest.approx(min(1.0, ehi), abs=1e-12)
    assert (lo, hi) == pytest.approx(wilson_interval(k, n), abs=1e-12)


def test_wilson_known_values():
    assert wilson(149, 150) == pytest.approx((0.9632071602, 0.9988221987), abs=1e-9)
    assert wilson(150, 150) == pytest.approx((150 / (150 + Z * Z), 1.0), abs=1e-12)


def test_table1_cells_are_exact(sweep):
    assert main([str(sweep)]) == 0
    text = (sweep / "report" / "report.md").read_text()
    rows = md_rows(text, "## sac beside the letter")
    # header: intensity, letter, intensity, letter, ...
    assert list(rows) == ["Success rate", "AUV1", "AUV2", "AUV3", "Average"]
    assert rows["Success rate"] == ["0.25 m/s", "letter", "0.50 m/s", "letter", "0.75 m/s", "letter",
                                    "1.00 m/s", "letter"]  # fmt: skip
    for j, inten in enumerate((0.25, 0.5, 0.75)):
        ks = [SAC[(inten, s)] for s in (0, 1)]
        for a in range(3):
            expect = cell_text(sum(k[a] for k in ks), 300, [k[a] / 150 for k in ks])
            assert rows[f"AUV{a + 1}"][2 * j] == expect
        expect = cell_text(sum(map(sum, ks)), 900, [sum(k) / 450 for k in ks])
        assert rows["Average"][2 * j] == expect
    # the letter's numbers beside ours; no sac result at 1.0 m/s reads n/a, never a number
    assert [rows[r][1] for r in ("AUV1", "AUV2", "AUV3", "Average")] == ["100%", "99%", "99%", "99.33%"]
    assert [rows[r][7] for r in ("AUV1", "AUV2", "AUV3", "Average")] == ["89%", "85%", "86%", "86.67%"]
    assert [rows[r][6] for r in ("AUV1", "AUV2", "AUV3", "Average")] == ["n/a"] * 4
    # a literal spot check: AUV1 at 0.25 m/s is 299 of 300
    assert rows["AUV1"][0] == "99.67% [98.14, 99.94] (2 seeds: 99.33–100.00)"
    los = md_rows(text, "## los (baseline")
    assert los["AUV2"][3] == cell_text(LOS[1.0][1], 150)
    summary = md_rows(text, "## Average success by policy")
    assert summary["letter (VHM-SAC)"] == ["99.33%", "95.33%", "89.33%", "86.67%"]
    gap = 100 * sum(map(sum, [SAC[(0.5, 0)], SAC[(0.5, 1)]])) / 900 - 95.33
    assert summary["sac − letter"] == ["+0.11 pp", f"{gap:+.2f} pp", "-0.55 pp", "n/a"]
    assert "random" in summary and summary["random"][0] == cell_text(1, 450)


def _png(path: Path) -> np.ndarray:
    img = iio.imread(path)
    assert img.ndim == 3 and img.shape[2] in (3, 4) and img.dtype == np.uint8
    assert img[..., :3].std() > 10  # drawn, not blank
    return img


def test_pngs_are_images_of_the_expected_size(sweep):
    assert main([str(sweep), "--out", str(sweep / "out")]) == 0
    out = sweep / "out"
    assert sorted(p.name for p in out.iterdir()) == [
        "learning_curve.png", "report.md", "table1.png", "trajectories.png",
    ]  # fmt: skip
    assert _png(out / "table1.png").shape[:2] == (round(4.5 * 110), 10 * 110)
    assert _png(out / "trajectories.png").shape[:2] == (7 * 110, round(3 * 4.5 * 110))
    assert _png(out / "learning_curve.png").shape[:2] == (round(3.8 * 110), round(3 * 4.5 * 110))
    text = (out / "report.md").read_text()
    for name in ("table1.png", "trajectories.png", "learning_curve.png"):
        assert f"![{name}]({name})" in text


def test_figure_content(sweep):
    inputs = collect([sweep])
    tables = build_tables(inputs.results)
    main_t, others = tables[0], tables[1:]
    fig = figures.table1_figure(main_t, others)
    (ax,) = fig.axes
    assert ax.get_xlabel() == "ocean current intensity (m/s)" and ax.get_ylabel() == "success rate (%)"
    assert [t.get_text() for t in ax.get_xticklabels()] == ["0.25", "0.50", "0.75", "1.00"]
    bars = {p.get_gid(): p.get_height() for p in ax.patches if p.get_gid()}
    assert len(bars) == 12  # 3 intensities x (3 AUVs + Average); 1.0 m/s has none
    ks = [SAC[(0.5, s)][1] for s in (0, 1)]
    assert bars["bar:AUV2:0.5"] == pytest.approx(100 * sum(ks) / 300)
    assert sum(t.get_text() == "n/a" for t in ax.texts) == 4
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert {"AUV1", "AUV2", "AUV3", "Average", "letter", "los (average)", "random (average)"} <= set(legend)

    ex = [r for r in main_t.results if r.episode_example]
    fig = figures.trajectories_figure(sorted(ex, key=lambda r: r.intensity))
    assert len(fig.axes) == 6
    top, side = fig.axes[0], fig.axes[3]
    assert (top.get_xlabel(), top.get_ylabel()) == ("x east (m)", "y north (m)")
    assert (side.get_xlabel(), side.get_ylabel()) == ("distance along the pipeline (m)", "z up (m)")
    labels = [ln.get_label() for ln in top.get_lines()]
    assert ["pipeline", "AUV1", "AUV2", "AUV3"] == [x for x in labels if not x.startswith("_")]
    # side view: AUV heights above the pipe (standoff 2 m in the fixture), along-route distance 0..~100 m
    auv1 = [ln for ln in side.get_lines() if ln.get_label() == "AUV1"][0]
    assert auv1.get_ydata()[0] == pytest.approx(2.0) and auv1.get_xdata()[-1] == pytest.approx(
        math.hypot(100, 10), rel=0.05
    )

    fig = figures.learning_curve_figure(inputs.curves)
    assert [a.get_title() for a in fig.axes] == [f"sac, {i:g} m/s (2 seeds)" for i in (0.25, 0.5, 0.75)]
    assert fig.axes[0].get_xlabel() == "frames" and fig.axes[0].get_ylabel() == "eval success rate (%)"
    line = fig.axes[0].get_lines()[0]
    assert list(line.get_xdata()) == [200, 400, 600]


def _fails(args, capsys, *words):
    assert main([str(a) for a in args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("auv-report: error: ") and "Traceback" not in err
    for w in words:
        assert w in err, err
    return err


def test_dir_without_eval_results(tmp_path, capsys):
    (tmp_path / "empty" / ".hydra").mkdir(parents=True)
    write(tmp_path / "empty" / "meta.json", {"name": "not an eval"})
    _fails([tmp_path / "empty"], capsys, str(tmp_path / "empty"), "no eval results")
    assert not (tmp_path / "empty" / "report").exists()
    _fails([tmp_path / "nothere"], capsys, "no such file")


@pytest.mark.parametrize(
    "mutate,words",
    [
        (lambda d: d["per_agent"][0].update(success_rate=97.0), ["per_agent[0].success_rate", "[0, 1]"]),
        (lambda d: d.pop("mean_success_rate"), ["missing field 'mean_success_rate'"]),
        (lambda d: d.update(per_agent={"AUV1": 0.9}), ["per_agent must be a non-empty list"]),
        (lambda d: d["per_agent"][1].update(success_rate=0.5012), ["not a whole count"]),
        (lambda d: d.update(mean_success_rate=0.5), ["mean_success_rate"]),
        (lambda d: d.update(episode_example={"route": [[0, 0]], "agents": []}), ["episode_example"]),
        (lambda d: d.update(end_reasons=[{"success": 1}] * 3), ["end_reasons[0] must count"]),
        (lambda d: d.update(label=""), ["label must be a non-empty string or null"]),
        (lambda d: d.update(label=3), ["label must be a non-empty string or null, got 3"]),
        (
            lambda d: d.update(end_reasons=[{"success": 0, "collision": 0, "lost": 0, "timeout": 0}] * 3),
            ["end_reasons[0]", "disagrees with 144 successes of 150"],
        ),
    ],
)
def test_eval_json_of_another_schema(sweep, capsys, mutate, words):
    bad = sweep / "i0.5_s1" / "eval.json"
    d = json.loads(bad.read_text())
    mutate(d)
    write(bad, d)
    before = sorted(p.name for p in sweep.iterdir())
    _fails([sweep], capsys, str(bad), "not eval JSON of the auv-eval schema", *words)
    assert sorted(p.name for p in sweep.iterdir()) == before  # nothing written, no temp dir left


def test_a_file_argument_must_be_eval_json(tmp_path, capsys):
    f = write(tmp_path / "other.json", {"episodes": 3, "returns": [1, 2, 3]})
    _fails([f], capsys, "other.json", "missing field 'policy'")
    f = write(tmp_path / "broken.json", "{not json")
    _fails([f], capsys, "broken.json", "not valid JSON")


def test_mixed_seeds_with_missing_intensities(sweep, capsys):
    shutil.rmtree(sweep / "i0.5_s1")
    shutil.rmtree(sweep / "i0.25_s0")
    old = write(sweep / "report" / "report.md", "previous report\n")
    _fails([sweep], capsys, "mixed seeds", "seed 1 at 0.5 m/s", "seed 0 at 0.25 m/s", "--partial")
    assert old.read_text() == "previous report\n"  # untouched
    assert main([str(sweep), "--partial"]) == 0
    text = old.read_text()
    rows = md_rows(text, "## sac beside the letter")
    assert rows["AUV1"][0] == cell_text(SAC[(0.25, 1)][0], 150)  # seed 1 only
    assert rows["AUV1"][2] == cell_text(SAC[(0.5, 0)][0], 150)  # seed 0 only
    assert "--partial" in text


def test_duplicate_results_are_named(sweep, capsys):
    shutil.copytree(sweep / "i0.5_s0", sweep / "copy_of_i0.5_s0")
    _fails([sweep], capsys, "two results for intensity 0.5 seed 0", "copy_of_i0.5_s0")


def test_robust_policy_is_its_own_row_group(tmp_path):
    run = tmp_path / "robust" / "0"
    write(run / ".hydra" / "config.yaml", yaml.safe_dump(train_cfg(0.5, 0, intensity_range=[0.25, 1.0])))
    for inten, ks in LOS.items():
        write(run / f"eval_{inten}.json", eval_json("checkpoint", inten, ks, seed=1_000_000))
    sweep = make_sweep(tmp_path / "sweep", curves=False)
    out = tmp_path / "rep"
    assert main([str(sweep), str(tmp_path / "robust"), "--out", str(out)]) == 0
    text = (out / "report.md").read_text()
    rows = md_rows(text, "## sac-robust (policy")
    assert rows["AUV1"][3] == cell_text(LOS[1.0][0], 150)
    assert "learning_curve.png`: not drawn" in text


def test_warm_started_runs_and_labelled_evals_are_their_own_row_groups(tmp_path):
    """A run with init_from is sac-curriculum; an eval JSON's own label wins over what its run would give."""
    sweep = make_sweep(tmp_path / "sweep", curves=False)
    warm = tmp_path / "cur" / "i1.0_s0"
    write(warm / ".hydra" / "config.yaml", yaml.safe_dump({**train_cfg(1.0, 0), "init_from": "/x/i0.5_s0"}))
    write(warm / "eval.json", eval_json("checkpoint", 1.0, LOS[1.0], seed=0))
    base = tmp_path / "cur" / "base_s0" / "eval.json"  # a from-scratch run's eval, labelled by the launcher
    write(base, {**eval_json("checkpoint", 0.5, LOS[0.5], seed=0), "label": "sac-curriculum"})
    out = tmp_path / "rep"
    assert main([str(sweep), str(tmp_path / "cur"), "--out", str(out)]) == 0
    text = (out / "report.md").read_text()
    rows = md_rows(text, "## sac-curriculum (policy")
    assert rows["AUV2"][3] == cell_text(LOS[1.0][1], 150) and rows["AUV2"][1] == cell_text(LOS[0.5][1], 150)
    assert rows["AUV2"][0] == rows["AUV2"][2] == "n/a"
    sac = md_rows(text, "## sac beside the letter")
    assert sac["AUV1"][2] == cell_text(
        SAC[(0.5, 0)][0] + SAC[(0.5, 1)][0], 300, [SAC[(0.5, s)][0] / 150 for s in (0, 1)]
    )


def test_the_report_names_the_episodes_its_cells_ran_on(tmp_path):
    """Each eval JSON's env seeds (seed + eval.seed_offset, episodes) are listed, grouped by range."""
    for name, label, seed, offset, episodes in [("a", "sac-per-auv", 0, 3_000_000, 150),
                                                ("b", None, 2, 1_000_000, 150), ("c", "los-x", 0, 0, 50)]:  # fmt: skip
        d = {**eval_json("checkpoint", 0.5, (1, 2, 3)[:3], episodes=episodes, seed=seed), "label": label}
        d["config"] = {"eval": {"seed_offset": offset}}
        write(tmp_path / "in" / name / "eval.json", d)
    write(
        tmp_path / "in" / "d" / "eval.json", eval_json("los", 1.0, LOS[1.0], seed=0)
    )  # no config: not listed
    assert main([str(tmp_path / "in"), "--out", str(tmp_path / "rep")]) == 0
    line = next(
        x for x in (tmp_path / "rep" / "report.md").read_text().splitlines() if x.startswith("Evaluation")
    )
    assert line == (
        "Evaluation episodes (env seeds): 0..49 (los-x); 1000002..1000151 (sac); 3000000..3000149 (sac-per-auv)."
    )


def test_a_resumed_runs_own_config_wins_over_its_launch_config(tmp_path):
    """auv-train resume=RUN current.intensity_range=[...] rewrites RUN/config.yaml, not .hydra/config.yaml."""
    run = tmp_path / "cont"
    write(run / ".hydra" / "config.yaml", yaml.safe_dump(train_cfg(0.5, 0)))
    write(run / "config.yaml", yaml.safe_dump(train_cfg(0.5, 0, intensity_range=[0.25, 1.0])))
    write(run / "eval_i1.0.json", eval_json("checkpoint", 1.0, LOS[1.0], seed=0))
    out = tmp_path / "rep"
    assert main([str(run), "--out", str(out)]) == 0
    assert "## sac-robust beside the letter" in (out / "report.md").read_text()


def test_end_reasons_section(tmp_path):
    # per AUV (collision, lost, timeout) of 150 at each intensity; the rest succeed. 0.75 m/s has none recorded
    ends = {0.25: [(0, 30, 0), (1, 0, 2), (5, 5, 5)], 0.5: [(2, 3, 4), (0, 0, 0), (10, 20, 30)]}
    run = tmp_path / "sweep"
    for inten in (0.25, 0.5, 0.75):
        rows = ends.get(inten, [(0, 0, 0)] * 3)
        d = eval_json("los", inten, [150 - sum(r) for r in rows], seed=0)
        if inten in ends:
            d["end_reasons"] = [
                {"success": 150 - sum(r), "collision": r[0], "lost": r[1], "timeout": r[2]} for r in rows
            ]
        write(run / f"los_i{inten}" / "eval.json", d)
    out = tmp_path / "rep"
    assert main([str(run), "--out", str(out)]) == 0
    rows = md_rows((out / "report.md").read_text(), "## How the episodes ended")
    assert rows["los AUV1"] == ["0 / 30 / 0 of 150", "2 / 3 / 4 of 150", "n/a", "n/a"]
    assert rows["los AUV3"][:2] == ["5 / 5 / 5 of 150", "10 / 20 / 30 of 150"]
    # a policy without end reasons in any of its inputs gets no rows
    write(run / "random_i0.25" / "eval.json", eval_json("random", 0.25, [0, 0, 0], seed=0))
    assert main([str(run), "--out", str(out)]) == 0
    rows = md_rows((out / "report.md").read_text(), "## How the episodes ended")
    assert "los AUV1" in rows and not any(name.startswith("random") for name in rows)
    # without end reasons in any input, no section
    assert main([str(run / "los_i0.75"), "--out", str(tmp_path / "rep2")]) == 0
    assert "How the episodes ended" not in (tmp_path / "rep2" / "report.md").read_text()


def test_console_script_exit_code(tmp_path):
    exe = Path(sys.executable).with_name("auv-report")
    r = subprocess.run([str(exe), str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 2 and "no eval results" in r.stderr and "Traceback" not in r.stderr


def test_wandb_offline_logs_table_and_figures(tmp_path):
    sweep = make_sweep(tmp_path / "sweep", curves=False, baselines=False, backend="wandb")
    assert main([str(sweep)]) == 0  # logger=wandb in the runs' config: logged without asking
    runs = list((sweep / "report" / "wandb").glob("offline-run-*"))
    assert len(runs) == 1 and list(runs[0].glob("*.wandb"))
    media = {p.name.split("_")[0] for p in (runs[0] / "files" / "media").rglob("*") if p.is_file()}
    assert {"table1", "trajectories"} <= media


def test_checkpoint_eval_elsewhere_finds_its_training_run(tmp_path):
    """auv-eval policy=checkpoint in its own Hydra dir: the JSON's config.checkpoint leads to the run."""
    run = tmp_path / "train" / "dr_s0"
    write(run / ".hydra" / "config.yaml", yaml.safe_dump(train_cfg(0.5, 0, intensity_range=[0.25, 1.0])))
    (run / "policy.pt").write_bytes(b"")
    for inten, ks in LOS.items():
        d = eval_json("checkpoint", inten, ks, seed=0)
        d["config"] = {"policy": "checkpoint", "checkpoint": str(run / "policy.pt"), "seed": 0}
        job = tmp_path / "evals" / f"i{inten}"
        write(job / ".hydra" / "config.yaml", yaml.safe_dump({"policy": "checkpoint", "seed": 0}))
        write(job / "eval.json", d)
    (tmp_path / "evals" / "i1.0" / "eval.gif").write_bytes(b"GIF89a")
    assert main([str(tmp_path / "evals")]) == 0
    out = tmp_path / "evals" / "report"
    text = (out / "report.md").read_text()
    assert "## sac-robust beside the letter" in text
    assert (out / "cameras.gif").read_bytes() == b"GIF89a"
    assert "[cameras.gif](cameras.gif)" in text


def test_video_errors_are_named_before_anything_is_written(sweep, tmp_path, capsys):
    # the fixture's runs carry an empty policy.pt and a config without an env group: named, exit 2
    out = tmp_path / "rep"
    _fails([sweep, "--video", "--out", out], capsys, "env")
    assert not out.exists() and not list(tmp_path.glob(".report-*"))
    _fails([sweep, "--video", "--video-run", tmp_path, "--out", out], capsys, "has no policy.pt")
    bare = make_sweep(tmp_path / "bare", curves=False)
    for p in bare.rglob("policy.pt"):
        p.unlink()
    _fails([bare, "--video"], capsys, "--video: no run dir with policy.pt")


@pytest.mark.parametrize("intensity", [None, [0.25, 1.0]])
def test_learning_curve_of_a_domain_randomised_run(tmp_path, intensity):
    run = tmp_path / "robust" / "dr_s0"
    write(run / ".hydra" / "config.yaml", yaml.safe_dump(train_cfg(0.5, 0, intensity_range=[0.25, 1.0])))
    for frames in (100, 200):
        d = eval_json("checkpoint", 0.5, (1, 2, 3), episodes=10, seed=0, frames=frames)
        d["intensity"] = intensity
        write(run / "eval" / f"step_{frames}.json", d)
    write(run / "eval_i0.5.json", eval_json("checkpoint", 0.5, LOS[0.5], seed=0))
    assert main([str(tmp_path / "robust")]) == 0
    fig = figures.learning_curve_figure(collect([tmp_path / "robust"]).curves)
    assert [a.get_title() for a in fig.axes] == ["sac-robust, domain-randomised"]
    # as a Table 1 result (not a curve point) a range is refused, naming the file
    d = eval_json("checkpoint", 0.5, LOS[0.5], seed=0)
    d["intensity"] = [0.25, 1.0]
    bad = write(tmp_path / "dr.json", d)
    with pytest.raises(ReportError, match="intensity is a range"):
        collect([bad])


def test_learning_curve_against_wall_time_marks_the_first_pass_of_the_letter(tmp_path):
    """A run trained at 1 m/s, evaluated during training at 0.5 m/s (eval.intensity) with train_seconds: the
    wall-time figure and report.md's table give its first point at or above the letter's 95.33 %."""
    run = tmp_path / "robust" / "sac_s0"
    cfg = {**train_cfg(1.0, 0), "eval": {"intensity": 0.5}}
    write(run / ".hydra" / "config.yaml", yaml.safe_dump(cfg))
    points = {20000: ((5, 6, 7), 600.0), 40000: ((10, 9, 10), 1260.0), 60000: ((9, 9, 9), 1890.0)}
    for frames, (ks, secs) in points.items():
        d = eval_json("checkpoint", 0.5, ks, episodes=10, seed=0, frames=frames)
        write(run / "eval" / f"step_{frames}.json", {**d, "train_seconds": secs})
    write(run / "eval_i0.5.json", eval_json("checkpoint", 0.5, LOS[0.5], seed=0))
    out = tmp_path / "report"
    assert main([str(tmp_path / "robust"), "--out", str(out)]) == 0
    _png(out / "learning_curve_walltime.png")
    text = (out / "report.md").read_text()
    assert (
        "| `sac_s0` |  | 0.5 m/s | 3 | 96.7 % at 40k frames, 21 min | 90.0 % at 60k frames, 32 min |" in text
    )
    # a job warm-started from sac_s0's 40k checkpoint counts on from the end of sac_s0's training (1890 s)
    job = tmp_path / "robust" / "warm_s0"
    write(
        job / "config.yaml",
        yaml.safe_dump({**cfg, "init_from": str(run / "checkpoints" / "checkpoint-40000")}),
    )
    d = eval_json("checkpoint", 0.5, (10, 10, 10), episodes=10, seed=0, frames=10000)
    write(job / "eval" / "step_10000.json", {**d, "train_seconds": 300.0})
    assert main([str(tmp_path / "robust"), "--out", str(out)]) == 0
    row = "| `warm_s0` | sac_s0's checkpoint-40000 | 0.5 m/s | 1 | 100.0 % at 10k frames, 36 min |"
    assert row in (out / "report.md").read_text()
    shutil.rmtree(job)
    fig = figures.learning_curve_figure(collect([tmp_path / "robust"]).curves)
    assert [a.get_title() for a in fig.axes] == ["sac, 0.5 m/s"]  # the points' current, not the training one
    # without train_seconds: no wall-time figure, and report.md says why
    for f in (run / "eval").glob("step_*.json"):
        d = json.loads(f.read_text())
        d.pop("train_seconds")
        f.write_text(json.dumps(d))
    assert main([str(tmp_path / "robust"), "--out", str(out)]) == 0
    assert "learning_curve_walltime.png`: not drawn" in (out / "report.md").read_text()


def test_malformed_train_seconds_is_named(tmp_path, capsys):
    run = tmp_path / "r" / "sac_s0"
    write(run / ".hydra" / "config.yaml", yaml.safe_dump(train_cfg(0.5, 0)))
    d = eval_json("checkpoint", 0.5, (1, 2, 3), episodes=10, seed=0, frames=100)
    write(run / "eval" / "step_100.json", {**d, "train_seconds": "soon"})
    write(run / "eval_i0.5.json", eval_json("checkpoint", 0.5, LOS[0.5], seed=0))
    _fails([tmp_path / "r"], capsys, "step_100.json", "train_seconds must be a number >= 0")
