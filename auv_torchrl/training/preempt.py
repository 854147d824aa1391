"""Preemption: on SIGTERM, SIGUSR2 (Slurm's warning before a time limit) or a first Ctrl-C (SIGINT), a training
job finishes the step it is in, writes a checkpoint and stops; rerunning it resumes from there
(docs/REPORTING.md). A second Ctrl-C interrupts at once.

The collector's and the evaluator's worker processes start with these signals blocked, so a signal sent to the
whole process group (Slurm, a terminal) stops the learner cleanly instead of killing its workers under it. Where a
handler was installed before ours (submitit's, which requeues the job), `Preempted.chain()` calls it once the
checkpoint is written.
"""

from __future__ import annotations

import signal
import sys
import threading
from contextlib import contextmanager

from auv_torchrl.errors import AUVTorchRLError

SIGNALS = (signal.SIGTERM, signal.SIGUSR2, signal.SIGINT)


class Preempted(AUVTorchRLError):
    """The job stopped on a signal after writing its checkpoint."""

    def __init__(self, message: str, signum: int, previous):
        super().__init__(message)
        self.signum, self.previous = signum, previous

    @property
    def exit_code(self) -> int:
        return 128 + self.signum

    def chain(self) -> None:
        """The handler that was there before ours (submitit's requeue), if it is a Python callable (not for
        SIGINT, whose default handler only raises KeyboardInterrupt)."""
        if callable(self.previous) and self.signum != signal.SIGINT:
            self.previous(self.signum, None)


class StopOnSignal:
    """While entered (on the main thread), these signals only set `signum`; the training loop reads it at each
    step's end."""

    def __init__(self):
        self.signum: int | None = None
        self.previous: dict = {}

    def __enter__(self) -> StopOnSignal:
        if threading.current_thread() is threading.main_thread():
            self.previous = {s: signal.signal(s, self._on_signal) for s in SIGNALS}
        return self

    def __exit__(self, *exc) -> None:
        for s, handler in self.previous.items():
            signal.signal(s, handler)
        self.previous = {}

    def _on_signal(self, signum, frame) -> None:
        if self.signum is not None and signum == signal.SIGINT:
            raise KeyboardInterrupt
        if self.signum is None:
            name = signal.Signals(signum).name
            print(f"auv-train: {name}: checkpointing at the end of this step, then stopping", file=sys.stderr,
                  flush=True)  # fmt: skip
        self.signum = signum

    @property
    def requested(self) -> bool:
        return self.signum is not None

    def preempted(self, frames: int, where: str) -> Preempted:
        name = signal.Signals(self.signum).name
        return Preempted(
            f"stopped by {name} at {frames} frames; checkpoint {where} written: rerun the same command "
            f"(or auv-train resume=RUN_DIR) to continue from it",
            self.signum,
            self.previous.get(self.signum),
        )


@contextmanager
def signals_blocked():
    """The signals blocked while processes start (they inherit the mask); delivered here afterwards."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
