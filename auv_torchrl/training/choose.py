"""A job's evaluations: its candidate checkpoints exported and played on validation episodes, the recipe's
choice among them (training/select.py's rules), and the Table 1 evaluation, all through auv-eval's `run`,
in recipe.eval_workers processes side by side."""

from __future__ import annotations

import copy
import ctypes
import multiprocessing
import signal
from concurrent.futures import FIRST_EXCEPTION, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

from omegaconf import DictConfig

from auv_torchrl.config import compose
from auv_torchrl.errors import WorkerError
from auv_torchrl.training.export import export_policy
from auv_torchrl.training.select import best_whole, select_agents

PR_SET_PDEATHSIG = 1  # prctl(2)


def evaluate_at(
    cfg: DictConfig, policy: str, intensity: float, episodes: int, seed_offset: int, output: Path,
    checkpoint: Path | None = None, label: str | None = None,
) -> dict:  # fmt: skip
    """auv-eval of `policy` (los | random | checkpoint) in the job's env and current at `intensity`, episodes
    on env seeds seed + seed_offset + k, the eval JSON written to `output` (atomically; `label`: auv-report's
    row group). With eval.torch_threads (1): an episode is single-threaded work, and parallel jobs share the
    cores."""
    from auv_torchrl.evaluate import run

    ecfg = compose([], config_name="evaluate")
    ecfg.env, ecfg.current = copy.deepcopy(cfg.env), copy.deepcopy(cfg.current)
    ecfg.current.intensity, ecfg.current.intensity_range = float(intensity), None
    ecfg.seed, ecfg.policy = int(cfg.seed), policy
    ecfg.checkpoint = None if checkpoint is None else str(checkpoint)
    ecfg.eval.episodes, ecfg.eval.seed_offset = int(episodes), int(seed_offset)
    ecfg.eval.output, ecfg.eval.video, ecfg.label = str(output), False, label
    ecfg.eval.torch_threads = int(cfg.eval.torch_threads)
    return run(ecfg)


def evaluate_all(cfg: DictConfig, tasks: list[tuple]) -> None:
    """evaluate_at(cfg, *task) for every task, in recipe.eval_workers spawned processes (1: here, in turn).
    Each result is written atomically by its own evaluation, so a failure leaves only whole results."""
    workers = min(int(cfg.recipe.eval_workers), len(tasks))
    if workers <= 1:
        for task in tasks:
            evaluate_at(cfg, *task)
        return
    ctx = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_die_with_parent)
    try:
        futures = [pool.submit(evaluate_at, cfg, *task) for task in tasks]
        wait(futures, return_when=FIRST_EXCEPTION)
        pool.shutdown(wait=True, cancel_futures=True)  # the first error: the running ones end, no new ones
        for future in futures:
            if not future.cancelled():
                future.result()
    except BrokenProcessPool as exc:
        raise WorkerError(
            f"an evaluation worker process died, or its error could not be sent back ({exc}); the results "
            "written so far are kept, and the same command evaluates the rest"
        ) from None
    finally:
        pool.shutdown(wait=False, cancel_futures=True)


def _die_with_parent() -> None:
    """An evaluation worker gets SIGTERM when the job's process dies (Linux), so no orphan plays on."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):  # not Linux: the pool's own shutdown is all there is
        pass


def export_kept(run_dir: Path) -> list[Path]:
    """Each kept checkpoint of `run_dir` as RUN_DIR/select/<checkpoint>/policy.pt (kept from an earlier call:
    export_policy writes config.yaml first and policy.pt atomically, so a policy.pt there is a whole export).
    Returns the export dirs, oldest first."""
    out = []
    for ckpt in sorted(c for c in (run_dir / "checkpoints").glob("checkpoint-*") if c.is_dir()):
        dest = run_dir / "select" / ckpt.name
        if not (dest / "policy.pt").is_file():
            export_policy(ckpt, dest)
        out.append(dest)
    return out


def validate(cfg: DictConfig, wanted: list[tuple[Path, float, Path]]) -> list[Path]:
    """Each (candidate, intensity, output): the candidate's validation result there (recipe.val_episodes,
    recipe.val_seed_offset), played once (an existing `output` is kept). Returns the outputs in order."""
    r = cfg.recipe
    tasks = [
        ("checkpoint", inten, r.val_episodes, r.val_seed_offset, out, cand / "policy.pt")
        for cand, inten, out in wanted
        if not out.is_file()
    ]
    evaluate_all(cfg, tasks)
    return [out for _, _, out in wanted]


def choose(cfg: DictConfig, results: list[Path], out: Path) -> Path:
    """The policy the recipe's rule picks from candidates' validation `results`: recipe.select=policy the best
    whole candidate (its dir), agent each AUV's actor from its best candidate, composed in `out`."""
    if cfg.recipe.select == "policy":
        return best_whole(results)
    select_agents(out, results)
    return out
