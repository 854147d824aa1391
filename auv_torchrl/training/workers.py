"""Collector worker processes: is a worker alive, the error that names the dead ones, and a watch that stops
a wait on a dead worker."""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

from auv_torchrl.errors import WorkerError

# ray.exceptions' names for a dead actor or its worker process (matched by name: ray is an optional extra)
RAY_ACTOR_DEATHS = ("RayActorError", "WorkerCrashedError")


def _first_line(exc: BaseException) -> str:
    return next((line.strip() for line in str(exc).splitlines() if line.strip()), "")


class WorkerDied(RuntimeError):
    """Raised in the main thread by `WorkerWatch` when a worker dies during an armed wait."""


def pid_alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ", 1)[1][:1] not in ("Z", "X")
    except (OSError, IndexError):
        return False


def worker_error(pids: list[int], exc: BaseException) -> WorkerError:
    """One line naming the dead workers: local worker pids that are gone, or a Ray actor that died."""
    if any(cls.__name__ in RAY_ACTOR_DEATHS for cls in type(exc).__mro__):
        return WorkerError(
            f"a Ray collector actor died; training stopped ({type(exc).__name__}: {_first_line(exc)})"
        )
    dead = [(i, pid) for i, pid in enumerate(pids) if not pid_alive(pid)]
    if dead:
        names = ", ".join(f"collector worker {i} (pid {pid})" for i, pid in dead)
        return WorkerError(f"{names} died; training stopped ({type(exc).__name__}: {exc})")
    return WorkerError(f"collector failed: {type(exc).__name__}: {exc}")


class WorkerWatch:
    """Interrupts the main thread's wait on the collector when one of `pids` dies.

    torchrl's weight update waits up to WEIGHT_SYNC_TIMEOUT (60 s) for each worker's acknowledgement, which a
    dead worker never sends. While `armed()`, a thread checks the pids every `period` s and, on a dead one,
    sends the main thread SIGUSR1, whose handler raises `WorkerDied` in the wait. Outside armed sections the
    handler raises nothing (the loop's own checks find the dead worker) and passes a SIGUSR1 that is not ours
    to the handler installed before. A no-op off the main thread (signals reach only the main thread)."""

    def __init__(self, period: float = 0.5):
        self.pids: list[int] = []
        self.period = period
        self._armed = False
        self._stop = threading.Event()
        self._active = threading.current_thread() is threading.main_thread()
        self._thread = None
        if self._active:
            self._previous = signal.signal(signal.SIGUSR1, self._on_signal)
            self._main = threading.get_ident()
            self._thread = threading.Thread(target=self._run, name="collector-worker-watch", daemon=True)
            self._thread.start()

    def _dead(self) -> bool:
        return not all(pid_alive(p) for p in self.pids)

    def _run(self) -> None:
        while not self._stop.wait(self.period):
            if self._armed and self._dead():
                signal.pthread_kill(self._main, signal.SIGUSR1)

    def _on_signal(self, signum, frame) -> None:
        if self._armed and self._dead():
            self._armed = False  # one raise per wait
            raise WorkerDied("a worker died while the learner waited on the collector")
        if callable(self._previous):
            self._previous(signum, frame)

    @contextmanager
    def armed(self):
        self._armed = self._active
        try:
            yield
        finally:
            self._armed = False

    def close(self) -> None:
        if self._thread is None:
            return
        self._stop.set()
        self._thread.join()
        self._thread = None
        signal.signal(signal.SIGUSR1, signal.SIG_DFL if self._previous is None else self._previous)
