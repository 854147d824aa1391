"""WorkerWatch on real processes: a worker's death interrupts an armed blocking wait, and nothing else does."""

import multiprocessing
import signal
import subprocess
import sys
import threading
import time
from queue import Empty

import pytest

from auv_torchrl.training.workers import WorkerDied, WorkerWatch, worker_error


@pytest.fixture
def worker():
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
    yield proc
    proc.kill()
    proc.wait()


def test_a_dead_worker_interrupts_an_armed_wait_and_is_named(worker):
    q = multiprocessing.Queue()  # never written: the get blocks like torchrl's wait for a weight ack
    watch = WorkerWatch(period=0.1)
    watch.pids = [worker.pid]
    threading.Timer(0.5, worker.kill).start()
    t0 = time.monotonic()
    try:
        with pytest.raises(WorkerDied) as info, watch.armed():
            q.get(timeout=60)
    finally:
        watch.close()
    assert 0.4 < time.monotonic() - t0 < 10
    msg = str(worker_error([worker.pid], info.value))
    assert f"collector worker 0 (pid {worker.pid}) died" in msg and "WorkerDied" in msg


def test_unarmed_waits_and_live_workers_are_left_alone(worker):
    q = multiprocessing.Queue()
    watch = WorkerWatch(period=0.05)
    watch.pids = [worker.pid]
    try:
        with watch.armed(), pytest.raises(Empty):  # alive: the wait runs to its own timeout
            q.get(timeout=0.5)
        worker.kill()
        worker.wait()
        with pytest.raises(Empty):  # dead but not armed: the loop's own checks find it
            q.get(timeout=0.5)
    finally:
        watch.close()


def test_a_foreign_sigusr1_reaches_the_previous_handler_and_close_restores_it(worker):
    got = []
    before = signal.signal(signal.SIGUSR1, lambda signum, frame: got.append(signum))
    mine = signal.getsignal(signal.SIGUSR1)
    try:
        watch = WorkerWatch(period=0.05)
        watch.pids = [worker.pid]
        with watch.armed():
            signal.raise_signal(signal.SIGUSR1)
        watch.close()
        assert got == [signal.SIGUSR1]
        assert signal.getsignal(signal.SIGUSR1) is mine
    finally:
        signal.signal(signal.SIGUSR1, before)


def test_off_the_main_thread_the_watch_does_nothing(worker):
    out = {}

    def run():
        watch = WorkerWatch(period=0.05)
        watch.pids = [worker.pid]
        worker.kill()
        worker.wait()
        with watch.armed():
            time.sleep(0.3)
        watch.close()
        out["done"] = True

    t = threading.Thread(target=run)
    t.start()
    t.join(10)
    assert out == {"done": True}
