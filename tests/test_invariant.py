"""Refactors leave simulation and learning alone: the rollout fingerprints and the weights of a fixed-seed tiny
training equal, bit for bit, those of the reference commit REF (the code before issue 30's layout change),
checked out from this repository's history and run beside the working tree on the same machine."""

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
REF = "2ee1feb39d597bf6221142430f9ccf227e295f17"
PROBES = [  # (overrides, steps, seed) of `auv_torchrl.envs.fingerprint.fingerprint`
    (["env.camera.size=16"], 200, 3),
    (["env.camera.backend=raycast", "current.intensity=1.0", "env.camera.size=16"], 200, 5),
]
TINY = [
    "env.camera.size=16",
    "env.max_steps=40",
    "collector.total_frames=300",
    "collector.frames_per_batch=100",
    "collector.num_workers=1",
    "buffer.size=1000",
    "algo.batch_size=32",
    "algo.init_random_frames=100",
    "algo.updates_per_batch=2",
    "eval.every_frames=0",
    "checkpoint.every_frames=100",
    "logger.log_every_frames=100",
]


@pytest.fixture(scope="module")
def ref_tree(tmp_path_factory):
    """REF's files in a temporary folder (git archive), or a skip where the history lacks it."""
    have = subprocess.run(["git", "cat-file", "-e", f"{REF}^{{commit}}"], cwd=REPO, capture_output=True)
    if have.returncode != 0:
        pytest.skip(f"reference commit {REF[:12]} is not in this clone's history")
    out = tmp_path_factory.mktemp("ref")
    archive = subprocess.run(
        ["git", "archive", REF, "auv_torchrl", "conf"], cwd=REPO, capture_output=True, check=True
    )
    subprocess.run(["tar", "-x", "-C", str(out)], input=archive.stdout, check=True)
    return out


def _start(tree: Path, args: list[str]) -> subprocess.Popen:
    """`python ARGS` with `tree`'s auv_torchrl first on the path (cwd), started."""
    env = dict(
        os.environ, MUJOCO_GL="egl", PYOPENGL_PLATFORM="egl", AUV_NO_PROGRESS="1", PYTHONPATH=str(tree)
    )
    return subprocess.Popen(
        [sys.executable, *args], cwd=tree, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def _output(proc: subprocess.Popen, timeout: int = 300) -> str:
    """The stdout of a process `_start` began, once it exited 0."""
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    assert proc.returncode == 0, err[-3000:]
    return out


def _run_both(trees: tuple[Path, Path], args: list[str]) -> list[str]:
    """The same command in both trees side by side (the machine's cores), their stdouts."""
    procs = [_start(tree, args) for tree in trees]
    return [_output(p) for p in procs]


def _run(tree: Path, args: list[str]) -> str:
    return _output(_start(tree, args))


def _where(tree: Path) -> str:
    return _run(tree, ["-c", "import auv_torchrl; print(auv_torchrl.__file__)"]).strip()


def test_the_reference_tree_is_what_runs(ref_tree):
    assert _where(ref_tree).startswith(str(ref_tree))
    assert _where(REPO).startswith(str(REPO))


def test_fingerprint_digests_equal_the_reference(ref_tree):
    code = (
        "from auv_torchrl.envs.fingerprint import fingerprint\n"
        f"for overrides, steps, seed in {PROBES!r}:\n"
        "    print(*fingerprint(overrides, steps, seed))"
    )
    ours, theirs = _run_both((REPO, ref_tree), ["-c", code])
    assert len(ours.splitlines()) == len(PROBES) and ours == theirs, (ours, theirs)


def _weights_digest(policy: Path) -> str:
    import torch

    payload = torch.load(policy, map_location="cpu", weights_only=False)
    h = hashlib.sha256(repr(sorted(payload["spec"].items())).encode())
    for key in sorted(payload["state_dict"]):
        h.update(key.encode())
        h.update(payload["state_dict"][key].detach().contiguous().numpy().tobytes())
    return h.hexdigest()


def test_tiny_training_gives_the_reference_weights(ref_tree, tmp_path):
    runs = {tree: tmp_path / name for tree, name in ((REPO, "ours"), (ref_tree, "ref"))}
    procs = [
        _start(tree, ["-m", "auv_torchrl.train", *TINY, f"hydra.run.dir={d}"]) for tree, d in runs.items()
    ]
    for proc in procs:
        _output(proc)
    ours, theirs = (_weights_digest(d / "policy.pt") for d in runs.values())
    assert ours == theirs
