"""retain_freed_memory: a SAC update's freed and re-allocated activations stop costing page faults (real glibc,
real updates, each mode in a fresh process: the setting is process-wide)."""

import platform
import subprocess
import sys
import textwrap

import pytest

CODE = textwrap.dedent(
    """
    import resource, sys, torch
    torch.set_num_threads(1)
    if sys.argv[1] == "retain":
        from auv_torchrl.training.memory import retain_freed_memory
        assert retain_freed_memory()
    from auv_torchrl.agents.sac import NetSpec, SACAgents
    from auv_torchrl.bench.training import HP, _fake_replay_batch
    td = _fake_replay_batch(128, 32)
    agents = SACAgents(NetSpec(image_size=32), **HP)
    for _ in range(3):  # the heap grows to its peak over the first updates
        agents.update(td)
    faults = []
    for _ in range(11):
        before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        agents.update(td)
        faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
    print(sorted(faults)[len(faults) // 2])
    """
)


def _faults_per_update(mode: str) -> float:
    out = subprocess.run([sys.executable, "-c", CODE, mode], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    return float(out.stdout.split()[-1])


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="glibc's mallopt")
def test_an_updates_activations_stop_page_faulting():
    default, retained = _faults_per_update("default"), _faults_per_update("retain")
    # median over 11 updates; a retained heap still faults now and then (a late grow: 100-650 in one update),
    # so the mean of a few updates is not the measure. 2-core VMs: medians 3,000-5,300 by default (CI's machine:
    # a mean of 2,400), 0 retained.
    assert default > 500 and retained * 10 < default, (default, retained)
