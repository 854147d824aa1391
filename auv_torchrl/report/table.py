"""Table 1: per-AUV success rate with Wilson 95% intervals, seeds pooled, beside the letter's numbers."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from auv_torchrl.errors import ReportError
from auv_torchrl.eval_schema import wilson_interval as wilson  # the one Wilson interval (scipy's)
from auv_torchrl.report.results import EvalResult

INTENSITIES = (0.25, 0.5, 0.75, 1.0)
# The letter's Table 1 (success %, rows AUV1..3 then Average).
LETTER = {
    0.25: (100.0, 99.0, 99.0, 99.33),
    0.5: (97.0, 94.0, 95.0, 95.33),
    0.75: (91.0, 88.0, 89.0, 89.33),
    1.0: (89.0, 85.0, 86.0, 86.67),
}
LABEL_ORDER = ("sac", "sac-per-auv", "sac-curriculum", "sac-robust", "los", "random")


@dataclass
class Cell:
    k: int
    n: int
    seeds: list[int | None]
    seed_rates: list[float]  # per seed, for the range shown when several seeds are pooled

    @property
    def rate(self) -> float:
        return self.k / self.n

    @property
    def ci(self) -> tuple[float, float]:
        return wilson(self.k, self.n)


@dataclass
class Table:
    label: str
    intensities: list[float]
    n_agents: int
    cells: dict[tuple[int, float], Cell]  # (agent index, intensity); agent index n_agents = Average
    results: list[EvalResult]

    def cell(self, row: int, intensity: float) -> Cell | None:
        return self.cells.get((row, intensity))

    @property
    def row_names(self) -> list[str]:
        return [f"AUV{i + 1}" for i in range(self.n_agents)] + ["Average"]


def _key(x: float) -> float:
    return round(float(x), 6)


def check_seeds(results: list[EvalResult], allow_partial: bool = False) -> None:
    """Duplicates and unequal seed sets across intensities are named (one policy label at a time)."""
    by: dict[tuple[float, int | None], EvalResult] = {}
    for r in results:
        k = (_key(r.intensity), r.seed)
        if k in by:
            raise ReportError(
                f"{r.label}: two results for intensity {r.intensity} seed {r.seed}: {by[k].path} and {r.path}"
            )
        by[k] = r
    seeds_at: dict[float, set] = {}
    for i, s in by:
        seeds_at.setdefault(i, set()).add(s)
    every = set().union(*seeds_at.values())
    missing = [
        f"seed {s} at {i} m/s"
        for i in sorted(seeds_at)
        for s in sorted(every - seeds_at[i], key=lambda v: (v is None, v))
    ]
    if missing and not allow_partial:
        raise ReportError(
            f"{results[0].label}: mixed seeds with missing intensities: no result for "
            + ", ".join(missing)
            + " (run them, or pass --partial to pool the seeds that exist)"
        )


def build_table(label: str, results: list[EvalResult], allow_partial: bool = False) -> Table:
    mine = [r for r in results if r.label == label]
    if not mine:
        raise ReportError(f"no eval results for policy {label!r}")
    check_seeds(mine, allow_partial)
    n_agents = {r.n_agents for r in mine}
    if len(n_agents) != 1:
        raise ReportError(f"{label}: results disagree on the number of AUVs: {sorted(n_agents)}")
    (na,) = n_agents
    found = sorted({_key(r.intensity) for r in mine})
    intensities = sorted(set(INTENSITIES) | set(found))
    cells: dict[tuple[int, float], Cell] = {}
    for inten in found:
        group = sorted(
            (r for r in mine if _key(r.intensity) == inten), key=lambda r: (r.seed is None, r.seed)
        )
        n = sum(r.episodes for r in group)
        seeds = [r.seed for r in group]
        for a in range(na):
            cells[(a, inten)] = Cell(
                k=sum(r.successes[a] for r in group),
                n=n,
                seeds=seeds,
                seed_rates=[r.successes[a] / r.episodes for r in group],
            )
        # Average: all agent-episodes pooled, so its point value is the mean of the AUV rows
        cells[(na, inten)] = Cell(
            k=sum(sum(r.successes) for r in group),
            n=n * na,
            seeds=seeds,
            seed_rates=[sum(r.successes) / (r.episodes * na) for r in group],
        )
    return Table(label=label, intensities=intensities, n_agents=na, cells=cells, results=mine)


def labels_in(results: list[EvalResult]) -> list[str]:
    found = {r.label for r in results}
    return [x for x in LABEL_ORDER if x in found] + sorted(found - set(LABEL_ORDER))


def build_tables(results: list[EvalResult], allow_partial: bool = False) -> list[Table]:
    if not results:
        raise ReportError("no final eval results among the inputs (only learning-curve points, if any)")
    return [build_table(lb, results, allow_partial) for lb in labels_in(results)]


def letter(row: int, n_agents: int, intensity: float) -> float | None:
    vals = LETTER.get(_key(intensity))
    if vals is None or n_agents != 3:
        return None
    return vals[row]


# ---------------------------------------------------------------- markdown


def fmt_cell(c: Cell | None) -> str:
    if c is None:
        return "n/a"
    lo, hi = c.ci
    s = f"{100 * c.rate:.2f}% [{100 * lo:.2f}, {100 * hi:.2f}]"
    if len(c.seeds) > 1:
        s += f" ({len(c.seeds)} seeds: {100 * min(c.seed_rates):.2f}–{100 * max(c.seed_rates):.2f})"
    return s


def fmt_letter(v: float | None) -> str:
    return "n/a" if v is None else (f"{v:.2f}%" if v % 1 else f"{v:.0f}%")


def _row(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def table_markdown(t: Table, with_letter: bool) -> str:
    head = ["Success rate"]
    for i in t.intensities:
        head.append(f"{i:.2f} m/s")
        if with_letter:
            head.append("letter")
    lines = [_row(head), _row(["---"] * len(head))]
    for r, name in enumerate(t.row_names):
        name = f"**{name}**" if name == "Average" else name
        row = [name]
        for i in t.intensities:
            row.append(fmt_cell(t.cell(r, i)))
            if with_letter:
                row.append(fmt_letter(letter(r, t.n_agents, i)))
        lines.append(_row(row))
    return "\n".join(lines)


def summary_markdown(tables: list[Table]) -> str:
    """Average success by policy, the letter first, then the gap of the trained policy to the letter."""
    cols = sorted({i for t in tables for i in t.intensities})
    lines = [_row(["Average success"] + [f"{i:.2f} m/s" for i in cols]), _row(["---"] * (len(cols) + 1))]
    lines.append(_row(["letter (VHM-SAC)"] + [fmt_letter(letter(3, 3, i)) for i in cols]))
    for t in tables:
        lines.append(_row([t.label] + [fmt_cell(t.cell(t.n_agents, i)) for i in cols]))
    for t in tables:
        if t.label in ("los", "random"):
            continue
        gaps = []
        for i in cols:
            c, ref = t.cell(t.n_agents, i), letter(t.n_agents, t.n_agents, i)
            gaps.append("n/a" if c is None or ref is None else f"{100 * c.rate - ref:+.2f} pp")
        lines.append(_row([f"{t.label} − letter"] + gaps))
    return "\n".join(lines)


def inputs_markdown(tables: list[Table], base: Path | None) -> str:
    lines = [
        "| policy | intensity (m/s) | seed | episodes | routes | file |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for t in tables:
        for r in sorted(t.results, key=lambda r: (r.intensity, r.seed is None, r.seed)):
            p = r.path
            if base is not None:
                try:
                    p = r.path.resolve().relative_to(base.resolve())
                except ValueError:
                    pass
            seed = "n/a" if r.seed is None else str(r.seed)
            routes = str(r.raw.get("route_seeds", "n/a"))
            lines.append(_row([t.label, f"{r.intensity:.2f}", seed, str(r.episodes), routes, f"`{p}`"]))
    return "\n".join(lines)


def end_reasons_markdown(tables: list[Table]) -> str | None:
    """How each AUV's episodes ended (collision / lost track / time-out, of all episodes; the rest are
    successes), per policy and intensity, pooled over seeds; "n/a" where an input did not record it, no rows
    for a policy none of whose inputs did.
    None when no input records end reasons."""
    if not any(r.end_reasons for t in tables for r in t.results):
        return None
    cols = sorted({i for t in tables for i in t.intensities})
    head = ["collision / lost / time-out"] + [f"{i:.2f} m/s" for i in cols]
    lines = [_row(head), _row(["---"] * len(head))]
    for t in tables:
        if not any(r.end_reasons for r in t.results):
            continue  # a policy none of whose inputs records them: no rows of n/a
        for a in range(t.n_agents):
            row = [f"{t.label} AUV{a + 1}"]
            for i in cols:
                group = [r for r in t.results if _key(r.intensity) == i]
                if not group or any(r.end_reasons is None for r in group):
                    row.append("n/a")
                    continue
                n = sum(r.episodes for r in group)
                c = {k: sum(r.end_reasons[a][k] for r in group) for k in ("collision", "lost", "timeout")}
                row.append(f"{c['collision']} / {c['lost']} / {c['timeout']} of {n}")
            lines.append(_row(row))
    return "\n".join(lines)
