"""auv-bench's sac_update section on real updates: the stacked and loop timings, and their split into a fixed
cost per update and a cost per sample."""

import pytest

from auv_torchrl.bench.training import bench_sac_update


def test_sac_update_section_splits_fixed_and_per_sample_cost():
    res = bench_sac_update(batches=(2, 16), sizes=(32,), reps=1, rounds=1)
    rows = {b: res[f"32x32_batch{b}"] for b in (2, 16)}
    for row in rows.values():
        assert row["stacked_ms"] > 0 and row["loop_ms"] > 0 and row["stacked_vmap_ms"] > 0
        assert row["loop_over_stacked"] == pytest.approx(row["loop_ms"] / row["stacked_ms"], abs=0.02)
    sc = res["32x32_scaling"]
    assert sc["batches"] == [2, 16]
    for k in ("stacked", "loop"):
        for b, row in rows.items():  # the line passes through both measured batches
            assert sc[f"{k}_fixed_ms"] + b * sc[f"{k}_per_sample_ms"] == pytest.approx(
                row[f"{k}_ms"], abs=0.1
            )
    if sc["stacked_per_sample_ms"] > 0:
        ratio = sc["loop_per_sample_ms"] / sc["stacked_per_sample_ms"]
        assert sc["per_sample_loop_over_stacked"] == pytest.approx(ratio, abs=0.01)
    assert "64x64_scaling" not in res
