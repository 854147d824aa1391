"""Eval metrics and the JSON writer on hand-made episode records (no simulation needed)."""

import json
import os

import numpy as np
import pytest

from auv_torchrl.evaluation import check_result, summarize, wilson_interval, write_json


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
    got = wilson_interval(k, n)
    assert got == pytest.approx((lo, hi), abs=1e-12)


def test_wilson_agrees_with_scipy_and_brackets_the_rate():
    from scipy.stats import binomtest

    for n in (1, 7, 30, 150):
        for k in range(n + 1):
            ci = binomtest(k, n).proportion_ci(method="wilson")
            lo, hi = wilson_interval(k, n)
            assert (lo, hi) == pytest.approx((ci.low, ci.high), abs=1e-12)
            assert lo <= k / n <= hi


def test_wilson_rejects_impossible_counts():
    with pytest.raises(ValueError):
        wilson_interval(11, 10)


def _episode(success, collision, steps, vert, lat, view):
    return {
        "success": np.array(success),
        "collision": np.array(collision),
        "steps": np.array(steps),
        "abs_vertical": np.array(vert, float),
        "abs_lateral": np.array(lat, float),
        "in_view": np.array(view, float),
    }


def test_summarize_pools_steps_per_agent():
    eps = [
        _episode([True, False], [False, True], [10, 4], [5.0, 4.0], [2.0, 8.0], [10, 0]),
        _episode([True, True], [False, False], [30, 6], [3.0, 1.0], [6.0, 2.0], [20, 5]),
    ]
    a0, a1 = summarize(eps)
    assert a0["success_rate"] == 1.0 and a1["success_rate"] == 0.5
    assert a0["collisions"] == 0 and a1["collisions"] == 1
    assert a0["mean_vertical_error"] == pytest.approx(8.0 / 40) and a1["mean_lateral_error"] == 1.0
    assert a0["pipe_in_view"] == pytest.approx(30 / 40) and a1["pipe_in_view"] == 0.5
    assert a0["mean_steps"] == 20.0 and a1["mean_steps"] == 5.0
    assert a1["ci95"] == pytest.approx(wilson_interval(1, 2), abs=1e-4)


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
