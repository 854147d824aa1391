"""The default Hydra launcher of auv-train and auv-eval multiruns: `n_jobs` jobs at once on this machine, each in
a fresh process of its own (torchrl's collector workers cannot start inside joblib's pool workers).

Installed as `hydra_plugins.auv_torchrl_launcher` (pyproject.toml maps this folder there), where Hydra's plugin
discovery finds it; `register()` also registers it by hand for an editable install, whose mapped packages the
discovery does not walk. Each job writes its stdout and stderr to JOB_DIR/job.log; this process prints one line
as each job starts and ends. SIGTERM or SIGINT here is passed on to the running jobs (they checkpoint and stop),
no new job starts, and the sweep exits 1 once they have; rerunning the same command continues it.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import signal
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from multiprocessing.connection import wait
from pathlib import Path
from typing import Any

import cloudpickle
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from hydra.core.singleton import Singleton
from hydra.core.utils import JobReturn, JobStatus, configure_log, filter_overrides, run_job, setup_globals
from hydra.plugins.launcher import Launcher
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, open_dict

log = logging.getLogger(__name__)


@dataclass
class LocalParallelConf:
    _target_: str = "hydra_plugins.auv_torchrl_launcher.LocalParallelLauncher"
    n_jobs: int = 2  # jobs at once (conf/hydra/launcher/local_parallel.yaml sets it)


ConfigStore.instance().store(group="hydra/launcher", name="local_parallel_schema", node=LocalParallelConf)


class JobFailed(RuntimeError):
    pass


class LocalParallelLauncher(Launcher):
    def __init__(self, n_jobs: int = 2) -> None:
        self.n_jobs = int(n_jobs)
        self.config: DictConfig | None = None
        self.hydra_context: HydraContext | None = None
        self.task_function: TaskFunction | None = None

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig) -> None:
        self.config, self.hydra_context, self.task_function = config, hydra_context, task_function

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
        if self.n_jobs < 1:
            raise ValueError(f"hydra.launcher.n_jobs must be >= 1, got {self.n_jobs}")
        sweep_dir = Path(str(self.config.hydra.sweep.dir))
        sweep_dir.mkdir(parents=True, exist_ok=True)
        configure_log(self.config.hydra.hydra_logging, self.config.hydra.verbose)
        log.info(f"Launching {len(job_overrides)} jobs, {self.n_jobs} at once, in {sweep_dir}")
        return _Pool(self, job_overrides, initial_job_idx).run()


class _Pool:
    """The jobs of one launch, `n_jobs` at a time, each a spawned (non-daemon) process."""

    def __init__(self, launcher: LocalParallelLauncher, job_overrides, first_idx: int):
        self.launcher = launcher
        self.todo = [(first_idx + i, list(o)) for i, o in enumerate(job_overrides)]
        self.results: dict[int, JobReturn] = {}
        self.running: dict[Any, tuple] = {}  # sentinel -> (idx, overrides, process, start time, its pipe)
        self.stop_signal: int | None = None
        self.ctx = mp.get_context("spawn")

    def run(self) -> list[JobReturn]:
        order = [idx for idx, _ in self.todo]
        previous = {s: signal.signal(s, self._on_signal) for s in (signal.SIGTERM, signal.SIGINT)}
        try:
            while self.todo or self.running:
                while self.todo and len(self.running) < self.launcher.n_jobs and self.stop_signal is None:
                    self._start(*self.todo.pop(0))
                if not self.running:
                    break
                for sentinel in wait(list(self.running), timeout=1.0):
                    self._finish(sentinel)
        finally:
            for s, h in previous.items():
                signal.signal(s, h)
        failed = [r for r in self.results.values() if r.status == JobStatus.FAILED]
        if self.stop_signal is not None:
            name = signal.Signals(self.stop_signal).name
            print(f"auv-launcher: stopped by {name}: {len(self.results)} of {len(order)} jobs ran, "
                  f"{len(failed)} did not finish; rerun the same command to continue", file=sys.stderr, flush=True)  # fmt: skip
            sys.exit(1)
        if failed:
            print(f"auv-launcher: {len(failed)} of {len(order)} jobs failed (see their job.log above); rerun the "
                  f"same command to retry them, the finished ones are kept", file=sys.stderr, flush=True)  # fmt: skip
            sys.exit(1)
        return [self.results[i] for i in order]

    def _on_signal(self, signum, frame) -> None:
        if self.stop_signal is None:
            self.stop_signal = signum
            for _, _, proc, _, _ in self.running.values():
                if proc.pid is not None:
                    os.kill(proc.pid, signal.SIGTERM)  # the job checkpoints and stops

    def _start(self, idx: int, overrides: list[str]) -> None:
        lz = self.launcher
        # cloudpickle, as Hydra's joblib and submitit launchers: the singletons hold OmegaConf's resolvers
        payload = cloudpickle.dumps(
            (idx, overrides, lz.hydra_context, lz.config, lz.task_function, Singleton.get_state())
        )
        parent, child = self.ctx.Pipe(duplex=False)
        proc = self.ctx.Process(target=_child, args=(payload, child), name=f"hydra-job-{idx}", daemon=False)
        proc.start()
        child.close()
        self.running[proc.sentinel] = (idx, overrides, proc, time.perf_counter(), parent)
        if self.stop_signal is not None:  # the signal came while it started: it stops too
            os.kill(proc.pid, signal.SIGTERM)
        print(f"auv-launcher: #{idx} {' '.join(filter_overrides(overrides))} (pid {proc.pid})", flush=True)

    def _finish(self, sentinel) -> None:
        idx, overrides, proc, t0, conn = self.running.pop(sentinel)
        proc.join()
        got = []
        while conn.poll():
            try:
                got.append(conn.recv())
            except EOFError:
                break
        conn.close()
        job_dir = next((m for m in got if isinstance(m, str)), None)
        ret = next((m for m in got if isinstance(m, JobReturn)), None)
        wall = time.perf_counter() - t0
        if ret is not None and ret.status == JobStatus.COMPLETED:
            print(f"auv-launcher: #{idx} done in {wall:.0f} s: {job_dir}", flush=True)
        else:
            why = f"exited with code {proc.exitcode}" if ret is None else "failed"
            last = _last_line(job_dir)
            stopped = _stop_line(job_dir) if ret is None and _stopped_code(proc.exitcode) else ""
            if stopped:  # auv-train checkpointed on a signal and exited
                why, last = "stopped", stopped
            where = f"log: {job_dir}/job.log" if job_dir else "it stopped before its job dir was made"
            print(f"auv-launcher: #{idx} {why} after {wall:.0f} s: {last or '(no output)'} ({where})",
                  file=sys.stderr, flush=True)  # fmt: skip
            if ret is None:
                ret = JobReturn(overrides=overrides, status=JobStatus.FAILED)
                ret.return_value = JobFailed(f"job #{idx} ({' '.join(overrides)}) {why}: {last}")
        self.results[idx] = ret


def _stopped_code(code: int | None) -> bool:
    """auv-train's exit code after a signal's checkpoint: 128 + the signal (imported here, not at the top: Hydra
    imports this plugin wherever it composes a config, the env's layer included)."""
    from auv_torchrl.training.preempt import SIGNALS

    return code in {128 + s for s in SIGNALS}


def _log_lines(job_dir: str | None) -> list[str]:
    try:
        return (Path(job_dir) / "job.log").read_text(errors="replace").strip().splitlines()
    except (OSError, TypeError):
        return []


def _last_line(job_dir: str | None) -> str:
    lines = _log_lines(job_dir)
    return lines[-1].strip() if lines else ""


def _stop_line(job_dir: str | None) -> str:
    """auv-train's "stopped by SIGNAL at N frames; checkpoint ... written" line among job.log's last 5 (the log
    is appended to: an earlier part's is further up), or ""."""
    tail = _log_lines(job_dir)[-5:]
    return next((ln.strip() for ln in reversed(tail) if ln.startswith("auv-train: stopped by ")), "")


def _child(payload, conn) -> None:
    """One job in this fresh process, as Hydra's launchers run it; its output to JOB_DIR/job.log."""
    idx, overrides, hydra_context, config, task_function, singleton_state = cloudpickle.loads(payload)
    setup_globals()
    Singleton.set_state(singleton_state)
    sweep_config = hydra_context.config_loader.load_sweep_config(config, list(overrides))
    with open_dict(sweep_config):
        sweep_config.hydra.job.id = f"{sweep_config.hydra.job.name}_{idx}"
        sweep_config.hydra.job.num = idx
    HydraConfig.instance().set_config(sweep_config)
    job_dir = Path(str(sweep_config.hydra.sweep.dir)) / str(sweep_config.hydra.sweep.subdir)
    job_dir.mkdir(parents=True, exist_ok=True)
    conn.send(str(job_dir))
    with open(job_dir / "job.log", "ab", buffering=0) as out:
        for fd in (1, 2):
            os.dup2(out.fileno(), fd)
    ret = run_job(hydra_context=hydra_context, config=sweep_config, task_function=task_function,
                  job_dir_key="hydra.sweep.dir", job_subdir_key="hydra.sweep.subdir")  # fmt: skip
    if ret.status == JobStatus.FAILED:
        import traceback

        try:
            _ = ret.return_value  # raises the job's own exception
        except (
            BaseException
        ) as exc:  # the job's own exception: its traceback to job.log, a picklable summary back
            traceback.print_exception(exc)
            ret.return_value = JobFailed(f"job #{idx} failed: {type(exc).__name__}: {exc}")
    ret.hydra_cfg = None  # the parent has the config; a smaller message back
    conn.send(ret)
    conn.close()


def register() -> None:
    """Make this launcher known to Hydra where discovery misses it (an editable install)."""
    from hydra.core.plugins import Plugins

    Plugins.instance().register(LocalParallelLauncher)
