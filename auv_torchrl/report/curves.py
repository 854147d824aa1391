"""The learning curve against wall time: training-time eval points that record the run's `train_seconds`.

Each run's mean success over its AUVs per eval/step_<frames>.json, against its training wall time; the letter's
Average at the point's intensity beside it, and the first point at or above it (figures.walltime_figure draws
them). A run warm-started from another collected run's checkpoint (its config.yaml's init_from, e.g. a job from
its start stage) continues that run's clock: its minutes count on from the end of that run's training.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from auv_torchrl.report.results import EvalResult, load_train_config
from auv_torchrl.report.table import letter

AVERAGE_ROW = 3  # the letter's Average row at each intensity


@dataclass
class TimedCurve:
    run: Path
    intensity: float
    minutes: list[float]
    frames: list[int]
    success: list[float]  # mean over the AUVs, %
    episodes: int
    letter: float | None  # the letter's Average at `intensity`, %
    first: int | None  # index of the first point at or above `letter`
    start: str | None = None  # "<run>'s <checkpoint>": the collected run and checkpoint it continues


def timed_curves(curves: dict[Path, list[EvalResult]]) -> list[TimedCurve]:
    """The runs whose every point is at one fixed intensity and records train_seconds."""
    out = []
    for run, pts in sorted(curves.items()):
        offset, start = _continued(run, curves)
        secs = [p.train_seconds for p in pts]
        if any(s is None for s in secs) or any(p.intensity_range is not None for p in pts):
            continue
        if len({p.intensity for p in pts}) != 1:
            continue
        inten = pts[0].intensity
        success = [100 * sum(p.successes) / (p.episodes * p.n_agents) for p in pts]
        bar = letter(AVERAGE_ROW, pts[0].n_agents, inten)
        first = None if bar is None else next((i for i, s in enumerate(success) if s >= bar), None)
        out.append(
            TimedCurve(
                run,
                inten,
                [(offset + s) / 60 for s in secs],
                [p.frames for p in pts],
                success,
                pts[0].episodes,
                bar,
                first,
                start,
            )
        )
    return out


def _continued(run: Path, curves: dict[Path, list[EvalResult]], depth: int = 0) -> tuple[float, str | None]:
    """(seconds, label): the training time of the collected run whose checkpoint `run` was warm-started from (a
    start stage ends before its jobs start: its last point's time), plus that run's own offset; (0, None) if none."""
    init = (load_train_config(run) or {}).get("init_from")
    if not init or depth > 8:
        return 0.0, None
    ckpt = Path(init)
    parent = next((r for r in curves if r.resolve() == ckpt.parent.parent.resolve()), None)
    timed = [p for p in curves.get(parent, []) if p.train_seconds is not None]
    if not timed:
        return 0.0, None
    last = max(timed, key=lambda p: p.frames)
    offset, _ = _continued(parent, curves, depth + 1)
    return offset + last.train_seconds, f"{parent.name}'s {ckpt.name}"


def curves_markdown(curves: list[TimedCurve], base: Path) -> str:
    rows = [
        "| run | continues | eval current | points | first at or above the letter | last point |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for c in curves:
        run = c.run.relative_to(base) if c.run.is_relative_to(base) else c.run
        if c.letter is None:
            first = "no letter value at this current"
        elif c.first is None:
            first = f"not reached ({c.letter:.2f} %)"
        else:
            i = c.first
            first = f"{c.success[i]:.1f} % at {c.frames[i] // 1000}k frames, {c.minutes[i]:.0f} min"
        last = f"{c.success[-1]:.1f} % at {c.frames[-1] // 1000}k frames, {c.minutes[-1]:.0f} min"
        rows.append(
            f"| `{run}` | {c.start or ''} | {c.intensity:g} m/s | {len(c.frames)} | {first} | {last} |"
        )
    return "\n".join(rows)
