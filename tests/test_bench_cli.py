"""auv-bench: the sections it is asked for, a table on stdout and the same figures with the machine in JSON."""

import json

import torch

from auv_torchrl.bench.cli import main


def test_bench_writes_the_table_and_json(tmp_path, capsys):
    out = tmp_path / "bench.json"
    threads = torch.get_num_threads()
    torch.set_num_threads(2)  # env_goal times one core; sections after it must get the process's threads back
    try:
        assert main(["--quick", "--only", "env_goal", "replay", "--json", str(out)]) == 0
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(threads)
    table = capsys.readouterr().out
    res = json.loads(out.read_text())
    assert set(res) == {"machine", "env_goal", "replay"} and res["machine"]["cpus"] >= 1
    goal = res["env_goal"]
    assert "error" not in goal and "error" not in res["replay"], res
    assert goal["camera"] == "32x32 raycast" and goal["n_agents"] == 3 and goal["steps"] == 200
    assert goal["goal_steps_per_s"] == 1000
    assert goal["meets_goal"] == (goal["torchrl_steps_per_s"] >= 1000) and goal["torchrl_steps_per_s"] > 0
    assert "env_goal.meets_goal" in table and "replay." in table
    assert not list(tmp_path.glob("*.tmp"))  # written whole


def test_scaling_runs_only_when_named_and_reports_local_collectors_and_updates():
    """`auv-bench` alone leaves out the scaling section (it starts Ray); its local half measures for real."""
    from auv_torchrl.bench.cli import ON_REQUEST, SECTIONS
    from auv_torchrl.bench.scaling import bench_scaling

    assert "scaling" in SECTIONS and "scaling" in ON_REQUEST
    res = bench_scaling(frames=100, workers=(1,), batches=(4,), reps=1, ray=False)
    assert res["local_1_frames_per_s"] > 0 and res["update_cpu_batch4_ms"] > 0
    assert (res.get("cuda") == "not available") == (not torch.cuda.is_available())
