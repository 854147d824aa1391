"""collector.backend=ray end to end: auv-train with torchrl's RayCollector on real Ray instances.

Ray only ever runs inside a private network namespace holding nothing but loopback (`unshare --net`): this
process cannot unshare itself, so each test runs one shell script there, which starts the training (and a Ray
head, where the test needs one) and prints what listens (`ss -tlnH`) while Ray is up. Without the namespace
(no root, no unshare) the tests skip and say why."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from training_helpers import REPO, TINY

needs_netns = pytest.mark.skipif(
    shutil.which("unshare") is None
    or subprocess.run(["unshare", "--net", "true"], capture_output=True).returncode != 0,
    reason="Ray tests run only in a private network namespace, and `unshare --net true` fails here",
)

RAY = [*TINY, "env.camera.backend=raycast", "collector.backend=ray"]
TRAIN = f"{sys.executable} -m auv_torchrl.train"
PRELUDE = """set -u
ip link set lo up
export MUJOCO_GL=egl PYOPENGL_PLATFORM=egl AUV_NO_PROGRESS=1
listening() { echo "LISTEN-BEGIN"; ss -tlnH; echo "LISTEN-END"; }
"""


def in_namespace(script: str, timeout: float) -> subprocess.CompletedProcess:
    """`script` (sh) in a fresh network namespace with only loopback, from the repo root."""
    return subprocess.run(
        ["unshare", "--net", "sh", "-c", PRELUDE + script],
        cwd=REPO,
        env=dict(os.environ, RAY_USAGE_STATS_ENABLED="0"),
        timeout=timeout,
        capture_output=True,
        text=True,
    )


def train_cmd(run_dir: Path, *extra: str) -> str:
    return " ".join([TRAIN, *RAY, *extra, f"hydra.run.dir={run_dir}"])


def listen_addresses(out: str) -> list[str]:
    """The local addresses of every listening socket that the script's `listening` printed."""
    addrs, inside = [], False
    for line in out.splitlines():
        if line.strip() in ("LISTEN-BEGIN", "LISTEN-END"):
            inside = line.strip() == "LISTEN-BEGIN"
        elif inside and line.split():
            addrs.append(line.split()[3])
    return addrs


def assert_clean(res: subprocess.CompletedProcess) -> None:
    """Nothing listened beyond loopback, and no Ray process is left."""
    for addr in listen_addresses(res.stdout):
        host = addr.rsplit(":", 1)[0]
        assert host in ("127.0.0.1", "[::1]", "[::ffff:127.0.0.1]"), f"listening beyond loopback: {addr}"
    left = subprocess.run(["pgrep", "-f", "raylet"], capture_output=True, text=True).stdout
    assert left == "", f"Ray processes left: {left}"


def assert_finished(run_dir: Path, frames: int) -> None:
    assert (run_dir / "policy.pt").is_file()
    assert json.loads((run_dir / "summary.json").read_text())["frames"] == frames
    assert (run_dir / "eval" / f"step_{frames}.json").is_file()  # the final evaluation's JSON


@pytest.mark.slow  # ~55 s on 2 loaded cores: Ray's start and the actors' imports
@needs_netns
def test_ray_run_on_a_private_instance(tmp_path):
    """ray.address=null: the run starts its own Ray instance, trains, evaluates, and stops it."""
    run_dir = tmp_path / "run"
    short = ["collector.total_frames=200", "eval.every_frames=200", "checkpoint.every_frames=200"]
    res = in_namespace(f"{train_cmd(run_dir, *short)}; rc=$?; listening; exit $rc", timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    assert_finished(run_dir, 200)
    assert_clean(res)


@pytest.mark.slow
@needs_netns
def test_ray_run_on_a_head_the_test_starts(tmp_path):
    """ray.address=127.0.0.1:PORT: the run joins a head started with `ray start`, which outlives the run; two
    envs in each remote collector (collector.envs_per_worker=2)."""
    run_dir, ray = tmp_path / "run", Path(sys.executable).parent / "ray"
    script = f"""
{ray} get-auth-token --generate >/dev/null 2>&1
{ray} start --head --node-ip-address=127.0.0.1 --port=6390 --include-dashboard=false --disable-usage-stats \
    >/dev/null || exit 90
{train_cmd(run_dir, "ray.address=127.0.0.1:6390", "collector.envs_per_worker=2")}; rc=$?
listening
pgrep -f raylet >/dev/null && echo HEAD-STILL-UP
{ray} stop --force >/dev/null 2>&1
exit $rc
"""
    res = in_namespace(script, timeout=400)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "HEAD-STILL-UP" in res.stdout  # joined a cluster: the run leaves it running
    assert_finished(run_dir, 400)
    assert listen_addresses(res.stdout)  # the head was listening, on loopback only
    assert_clean(res)


def test_ray_config_errors_name_the_setting():
    """backend=ray with the OpenGL camera, or an unknown backend: one ConfigError line before any worker."""
    from training_helpers import compose_tiny

    from auv_torchrl.errors import ConfigError
    from auv_torchrl.training.validate import check_config

    check_config(compose_tiny(["env.camera.backend=raycast", "collector.backend=ray"]))
    cases = {
        "collector.backend=ray needs env.camera.backend=raycast": ["collector.backend=ray"],
        "collector.backend must be one of": ["collector.backend=dask"],
        "collector.envs_per_worker applies to collector.backend=ray": ["collector.envs_per_worker=2"],
        "must split evenly": [
            "env.camera.backend=raycast",
            "collector.backend=ray",
            "collector.envs_per_worker=3",
        ],
    }
    for message, overrides in cases.items():
        with pytest.raises(ConfigError, match=message):
            check_config(compose_tiny(overrides))


@pytest.mark.slow
@needs_netns
def test_killed_ray_actor_stops_the_run_and_resume_finishes_it(tmp_path):
    """kill -9 of a collector actor after the first checkpoint: one error line within 30 s and exit 2, the
    checkpoint intact; `auv-train resume=RUN_DIR` then continues the ray run to its total frames."""
    run_dir = tmp_path / "run"
    ckpt = run_dir / "checkpoints" / "checkpoint-000000000200"
    script = f"""
{train_cmd(run_dir, "collector.total_frames=1000")} 2>{tmp_path}/err.txt &
train=$!
i=0; until [ -e {ckpt} ] || [ $i -ge 1800 ]; do sleep 0.1; i=$((i+1)); done
actor=$(pgrep -f '^ray::Collector' | head -n 1)
[ -n "$actor" ] || {{ echo NO-ACTOR; kill -9 $train; exit 91; }}
kill -9 $actor; t0=$(date +%s)
i=0; while kill -0 $train 2>/dev/null && [ $i -lt 600 ]; do sleep 0.1; i=$((i+1)); done
kill -0 $train 2>/dev/null && {{ echo HANG; kill -9 $train; }}
wait $train; echo "KILLED-RUN-RC=$? AFTER=$(( $(date +%s) - t0 ))"
{TRAIN} resume={run_dir} hydra.run.dir={tmp_path}/resume; rc=$?
listening
exit $rc
"""
    res = in_namespace(script, timeout=600)
    err = (tmp_path / "err.txt").read_text()
    assert "HANG" not in res.stdout and "NO-ACTOR" not in res.stdout, res.stdout[-2000:]
    line = next((x for x in res.stdout.splitlines() if x.startswith("KILLED-RUN-RC=")), res.stdout[-2000:])
    rc, after = (int(kv.split("=")[1]) for kv in line.split())
    assert rc == 2 and after <= 30, line
    errors = [x for x in err.splitlines() if x.startswith("auv-train: error:")]
    assert len(errors) == 1 and "Ray collector actor died" in errors[0], err[-3000:]
    assert res.returncode == 0, res.stderr[-3000:]
    assert_finished(run_dir, 1000)
    assert_clean(res)


def test_ray_collectors_private_names_used_by_its_shutdown_are_there():
    """AUVRayCollector.shutdown (after a dead actor) empties `_remote_collectors` and releases
    `_runtime_lease`, RayCollector's own attributes (docs/ARCHITECTURE.md, private API)."""
    import inspect

    pytest.importorskip("ray")
    from torchrl.collectors.distributed import RayCollector

    source = inspect.getsource(RayCollector)
    assert "self._remote_collectors = []" in source
    assert (
        "self._runtime_lease = _RayRuntimeLease.acquire(" in source
        and "self._runtime_lease.release()" in source
    )
