"""The episode record of real env rollouts, its reduction to the eval dict, Wilson intervals, the JSON writer."""

import json
import os

import numpy as np
import pytest

from auv_torchrl import make_env
from auv_torchrl.agents.baselines import make_policy
from auv_torchrl.eval_schema import END_REASONS
from auv_torchrl.evaluation import (
    camera_tiles,
    check_result,
    episode_example,
    episode_record,
    play_episode,
    progress_bar,
    summarize,
    wilson_interval,
    write_json,
)

TINY = ["env.camera.size=16", "env.pipeline.length=30", "env.max_steps=60", "current.intensity=0.25"]
INFO = ("next", "agents", "info")


@pytest.fixture(scope="module")
def env():
    e = make_env(TINY)
    yield e
    e.close()


@pytest.fixture(scope="module")
def played(env):
    """Random and LOS episodes on the same seeds: (trajectory, record, env status at its end)."""
    out = []
    for seed in (1_000_000, 1_000_001):
        for name in ("random", "los"):
            traj = play_episode(env, make_policy(name, env, seed=0), seed)
            out.append((traj, episode_record(traj), env.status()))
    return out


@pytest.mark.parametrize(
    "k,n,lo,hi",
    [
        # z = 1.959964; 0/n upper bound is z^2 / (n + z^2); others from the closed form
        (0, 10, 0.0, 0.2775327998628893),
        (10, 10, 0.7224672001371107, 1.0),
        (5, 10, 0.236593090512564, 0.7634069094874361),
        (1, 10, 0.017876213095072896, 0.4041500267952385),
        (142, 150, 0.8982961216180454, 0.9727304600798061),
    ],
)
def test_wilson_known_values(k, n, lo, hi):
    assert wilson_interval(k, n) == pytest.approx((lo, hi), abs=1e-12)


def test_wilson_of_no_episodes_and_impossible_counts():
    assert wilson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError):
        wilson_interval(11, 10)


def test_record_counts_each_agent_until_it_is_done(played):
    for traj, rec, _ in played:
        done = traj.get(("next", "agents", "done")).squeeze(-1).numpy()  # [T, N]
        assert bool(traj.get(("next", "done"))[-1]) and not traj.get(("next", "done"))[:-1].any()
        for i in range(done.shape[1]):
            steps = int(np.argmax(done[:, i])) + 1  # the step that ended agent i's episode
            assert rec["steps"][i] == steps
            vert = traj.get((*INFO, "vertical_error"))[:steps, i].abs().sum().item()
            view = traj.get((*INFO, "pipe_in_view"))[:steps, i].sum().item()
            assert rec["abs_vertical"][i] == pytest.approx(vert, rel=1e-6)
            assert rec["in_view"][i] == view


def test_record_end_reasons_are_how_each_auv_stopped(played):
    seen = set()
    for _, rec, st in played:
        want = {"success": st["success"], "collision": st["collision"], "lost": st["lost"],
                "timeout": st["truncated"]}  # fmt: skip
        for k in END_REASONS:
            np.testing.assert_array_equal(rec[k], np.asarray(want[k], bool).reshape(-1), err_msg=k)
        assert (sum(rec[k].astype(int) for k in END_REASONS) == 1).all()  # exactly one each
        seen |= {k for k in END_REASONS if rec[k].any()}
    assert {"success", "lost"} <= seen


def test_summarize_pools_steps_per_agent(played):
    records = [rec for _, rec, _ in played]
    res = summarize(records)
    assert res["episodes"] == len(records)
    for i, (agent, ends) in enumerate(zip(res["per_agent"], res["end_reasons"], strict=True)):
        steps = sum(int(r["steps"][i]) for r in records)
        succ = sum(bool(r["success"][i]) for r in records)
        assert agent["success_rate"] == succ / len(records) and ends["success"] == succ
        assert agent["mean_steps"] == round(steps / len(records), 2)
        assert agent["mean_lateral_error"] == round(sum(r["abs_lateral"][i] for r in records) / steps, 4)
        assert agent["ci95"] == [round(x, 4) for x in wilson_interval(succ, len(records))]
        assert sum(ends.values()) == len(records) and ends["running"] == 0
    assert res["mean_success_rate"] == round(float(np.mean([a["success_rate"] for a in res["per_agent"]])), 4)


def test_summarize_counts_episodes_cut_off_as_running(env):
    traj = env.rollout(5, make_policy("los", env), break_when_any_done=True)  # 5 of ~40 steps
    ends = summarize([episode_record(traj)])["end_reasons"]
    assert all(e == {"success": 0, "collision": 0, "lost": 0, "timeout": 0, "running": 1} for e in ends)


def test_example_and_tiles_come_from_the_trajectory(env, played):
    traj, rec, _ = played[1]
    ex = episode_example(traj, env)
    n = len(rec["steps"])
    assert len(ex["agents"]) == n and all(len(t) == traj.shape[0] + 1 for t in ex["agents"])
    last = traj.get(("next", "agents", "observation", "position"))[-1].numpy()
    assert np.allclose([t[-1] for t in ex["agents"]], last, atol=1e-3)
    assert len(ex["route"]) >= 2 and all(len(p) == 3 for p in ex["route"])
    tiles = camera_tiles(traj)
    pix = traj.get(("agents", "observation", "pixels"))
    assert tiles.shape == (traj.shape[0], 16, n * 16, 3) and tiles.dtype == np.uint8
    np.testing.assert_array_equal(tiles[0, :, 16:32], pix[0, 1].permute(1, 2, 0).numpy())  # AUV 2, step 0
    assert camera_tiles(traj, zoom=4).shape == (traj.shape[0], 64, n * 64, 3)


def test_progress_bar_is_off_where_stderr_is_no_terminal(monkeypatch):
    monkeypatch.delenv("TQDM_DISABLE", raising=False)
    bar = progress_bar(3)
    assert bar.disable and list(bar) == [0, 1, 2]  # pytest captures stderr: no terminal


def _result():
    agent = {
        "success_rate": 0.5,
        "ci95": [0.1, 0.9],
        "collisions": 0,
        "mean_vertical_error": 0.1,
        "mean_lateral_error": 0.2,
        "pipe_in_view": 1.0,
        "mean_steps": 3.0,
    }
    return {"policy": "los", "intensity": 0.25, "episodes": 2, "per_agent": [agent], "mean_success_rate": 0.5}


def test_check_result_names_what_is_wrong():
    check_result(_result())
    bad = _result()
    del bad["per_agent"][0]["pipe_in_view"]
    with pytest.raises(ValueError, match="per_agent"):
        check_result(bad)
    bad = _result()
    bad["per_agent"][0]["ci95"] = [0.6, 0.9]
    with pytest.raises(ValueError, match="bracket"):
        check_result(bad)
    bad = _result()
    del bad["mean_success_rate"]
    with pytest.raises(ValueError, match="mean_success_rate"):
        check_result(bad)


def test_write_json_is_atomic(tmp_path):
    path = tmp_path / "sub" / "eval.json"
    write_json(_result(), path)
    assert json.loads(path.read_text()) == _result()
    with pytest.raises(TypeError):
        write_json({"policy": object()}, path)  # not serialisable: the old file stays whole
    assert json.loads(path.read_text()) == _result()
    assert os.listdir(path.parent) == ["eval.json"]
