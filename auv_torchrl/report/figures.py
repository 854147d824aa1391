"""The report's figures; each function returns a matplotlib Figure (the CLI saves it, tests inspect it)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from auv_torchrl.report.curves import TimedCurve  # noqa: E402
from auv_torchrl.report.results import EvalResult  # noqa: E402
from auv_torchrl.report.table import Table, letter  # noqa: E402

AGENT_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink")


def table1_figure(main: Table, baselines: list[Table]) -> Figure:
    """Grouped bars per intensity (AUV rows + Average) with Wilson intervals; letter and baselines as markers."""
    rows = main.row_names
    n = len(rows)
    width = 0.8 / n
    fig, ax = plt.subplots(figsize=(10, 4.5), constrained_layout=True)
    x = np.arange(len(main.intensities))
    labelled: set[str] = set()

    def once(label: str) -> str | None:  # one legend entry per series, on its first drawn cell
        if label in labelled:
            return None
        labelled.add(label)
        return label

    for r, name in enumerate(rows):
        color = "0.35" if name == "Average" else AGENT_COLORS[r % len(AGENT_COLORS)]
        for j, inten in enumerate(main.intensities):
            xpos = x[j] - 0.4 + width * (r + 0.5)
            c = main.cell(r, inten)
            if c is None:
                ax.text(xpos, 2, "n/a", ha="center", va="bottom", rotation=90, fontsize=7)
                continue
            lo, hi = c.ci
            ax.bar(
                xpos,
                100 * c.rate,
                width * 0.9,
                color=color,
                label=once(name),
                yerr=[[100 * (c.rate - lo)], [100 * (hi - c.rate)]],
                capsize=2,
                gid=f"bar:{name}:{inten}",
            )
            ref = letter(r, main.n_agents, inten)
            if ref is not None:
                ax.plot(
                    xpos,
                    ref,
                    marker="_",
                    markersize=12,
                    markeredgewidth=2,
                    color="black",
                    label=once("letter"),
                )
    markers = {"los": "o", "random": "v", "sac-robust": "s"}
    for t in baselines:
        pts = [(j, t.cell(t.n_agents, i)) for j, i in enumerate(main.intensities)]
        xs = [x[j] for j, c in pts if c is not None]
        ys = [100 * c.rate for _, c in pts if c is not None]
        if xs:
            ax.plot(
                xs,
                ys,
                linestyle=":",
                marker=markers.get(t.label, "d"),
                color="0.2",
                label=f"{t.label} (average)",
            )
    ax.set_xticks(x, [f"{i:.2f}" for i in main.intensities])
    ax.set_xlabel("ocean current intensity (m/s)")
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(0, 105)
    ax.set_xlim(-0.5, len(main.intensities) - 0.5)
    ax.set_title(f"Table 1: success rate of {main.label} per AUV (95% Wilson intervals)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return fig


def _along(route: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Distance along the route polyline of each point's nearest route location."""
    a, b = route[:-1, :2], route[1:, :2]
    seg = b - a
    seg_len = np.linalg.norm(seg, axis=1)
    s0 = np.concatenate([[0.0], np.cumsum(seg_len)])[:-1]
    d = pts[:, None, :2] - a[None]
    t = np.clip((d * seg[None]).sum(-1) / np.maximum(seg_len**2, 1e-12)[None], 0.0, 1.0)
    near = a[None] + t[..., None] * seg[None]
    dist = np.linalg.norm(pts[:, None, :2] - near, axis=-1)
    j = dist.argmin(axis=1)
    return s0[j] + t[np.arange(len(pts)), j] * seg_len[j]


def trajectories_figure(examples: list[EvalResult]) -> Figure:
    """Fig. 3 of the letter: the AUV paths over the pipe route, top view (x-y) and side view (along-route, z)."""
    cols = len(examples)
    fig, axes = plt.subplots(2, cols, figsize=(4.5 * cols, 7), squeeze=False, constrained_layout=True)
    for j, r in enumerate(examples):
        ex = r.episode_example
        route = None if ex.get("route") is None else np.asarray(ex["route"], dtype=float)
        top, side = axes[0, j], axes[1, j]
        has_route = route is not None and len(route) > 1
        if route is not None:
            s_route = _along(route, route) if has_route else np.zeros(len(route))
            top.plot(route[:, 0], route[:, 1], color="0.3", linewidth=4, alpha=0.6, label="pipeline")
            side.plot(s_route, route[:, 2], color="0.3", linewidth=4, alpha=0.6, label="pipeline")
        for a, path in enumerate(ex["agents"]):
            p = np.asarray(path, dtype=float)
            c = AGENT_COLORS[a % len(AGENT_COLORS)]
            top.plot(p[:, 0], p[:, 1], color=c, label=f"AUV{a + 1}")
            top.plot(p[0, 0], p[0, 1], "o", color=c, markersize=4)
            top.plot(p[-1, 0], p[-1, 1], "x", color=c)
            s = _along(route, p) if has_route else p[:, 0]
            side.plot(s, p[:, 2], color=c, label=f"AUV{a + 1}")
        top.set_aspect("equal", adjustable="datalim")
        top.set_xlabel("x east (m)")
        top.set_ylabel("y north (m)")
        seed = "" if r.seed is None else f", seed {r.seed}"
        top.set_title(f"{r.label}, {r.intensity:.2f} m/s{seed}: top view")
        side.set_xlabel("distance along the pipeline (m)" if has_route else "x east (m)")
        side.set_ylabel("z up (m)")
        side.set_title("side view" if route is not None else "side view (route not recorded)")
        top.legend(fontsize=7, loc="best")
    return fig


def learning_curve_figure(curves: dict[Path, list[EvalResult]]) -> Figure:
    """Eval success vs frames per AUV: one panel per (policy, intensity); seeds as mean with min-max band."""
    groups: dict[tuple[str, float], list[list[EvalResult]]] = {}
    for pts in curves.values():
        r0 = pts[0]
        cfg = r0.train_cfg or {}
        if (cfg.get("eval") or {}).get("intensity") is not None:  # eval.intensity: the points' own current
            inten = -1.0 if r0.intensity_range is not None else r0.intensity
        elif r0.label == "sac-robust" or r0.intensity_range is not None:
            inten = -1.0
        else:
            inten = float((cfg.get("current") or {}).get("intensity", r0.intensity))
        key = (r0.label, inten)
        groups.setdefault(key, []).append(pts)
    keys = sorted(groups)
    fig, axes = plt.subplots(
        1, len(keys), figsize=(4.5 * len(keys), 3.8), squeeze=False, constrained_layout=True, sharey=True
    )
    for ax, key in zip(axes[0], keys, strict=True):
        runs = groups[key]
        frames = sorted(set.intersection(*[{p.frames for p in pts} for pts in runs]))
        na = runs[0][0].n_agents
        for a in range(na):
            c = AGENT_COLORS[a % len(AGENT_COLORS)]
            if len(runs) == 1 or not frames:  # one line per run when the seeds share no eval step
                for k, pts in enumerate(runs):
                    ys = [100 * p.successes[a] / p.episodes for p in pts]
                    ax.plot(
                        [p.frames for p in pts],
                        ys,
                        marker=".",
                        color=c,
                        label=f"AUV{a + 1}" if k == 0 else None,
                    )
                continue
            ys = np.array(
                [[100 * p.successes[a] / p.episodes for p in pts if p.frames in frames] for pts in runs]
            )
            ax.plot(frames, ys.mean(0), marker=".", color=c, label=f"AUV{a + 1}")
            ax.fill_between(frames, ys.min(0), ys.max(0), color=c, alpha=0.2)
        label, inten = key
        seeds = f" ({len(runs)} seeds)" if len(runs) > 1 else ""
        where = "domain-randomised" if inten < 0 else f"{inten:g} m/s"
        ax.set_title(f"{label}, {where}{seeds}")
        ax.set_xlabel("frames")
        ax.set_ylim(-2, 102)
        ax.legend(fontsize=7, loc="lower right")
    axes[0, 0].set_ylabel("eval success rate (%)")
    return fig


def walltime_figure(curves: list[TimedCurve]) -> Figure:
    """Mean success vs wall time, one line per run; the letter's Average and each run's first pass marked."""
    fig, ax = plt.subplots(figsize=(7.5, 4), constrained_layout=True)
    bars: set[float] = set()
    for k, c in enumerate(curves):
        color = f"C{k % 10}"
        name = c.run.name if c.start is None else f"{c.run.name} (from {c.start})"
        ax.plot(c.minutes, c.success, marker=".", color=color, label=f"{name}, {c.intensity:g} m/s")
        if c.letter is not None and c.letter not in bars:
            bars.add(c.letter)
            ax.axhline(c.letter, color="0.4", ls="--", lw=1, label=f"the letter at {c.intensity:g} m/s")
        if c.first is not None:
            i = c.first
            ax.plot(c.minutes[i], c.success[i], "*", color=color, ms=14,
                    label=f"first at or above: {c.frames[i] // 1000}k frames, {c.minutes[i]:.0f} min")  # fmt: skip
    ax.set_xlabel("training wall time (min)")
    ax.set_ylabel(f"mean success of the AUVs (%, {curves[0].episodes} episodes per point)")
    ax.set_ylim(-2, 102)
    ax.legend(fontsize=7, loc="lower right")
    return fig


def save(fig: Figure, path: Path, dpi: int = 110) -> None:
    fig.savefig(path, dpi=dpi, format="png")
    plt.close(fig)
