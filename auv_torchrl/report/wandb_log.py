"""Log the report's Table 1 and figures to the sweep's wandb group (offline unless told otherwise)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from auv_torchrl.errors import ConfigError
from auv_torchrl.report.results import Inputs
from auv_torchrl.report.table import Table, letter


def sweep_group(inputs: Inputs) -> tuple[str, str]:
    """(project, group): the runs' logger.project / logger.group, else the first input dir's name."""
    project, group = "auv-torchrl", None
    for cfg in inputs.runs.values():
        lg = (cfg or {}).get("logger") or {}
        project = lg.get("project") or project
        group = group or lg.get("group")
    if not group:
        root = inputs.roots[0]
        group = (root if root.is_dir() else root.parent).resolve().name
    return project, group


def sweep_mode(inputs: Inputs) -> str:
    """The runs' wandb mode (logger.mode), offline unless every run that says one says online."""
    modes = {((cfg or {}).get("logger") or {}).get("mode") for cfg in inputs.runs.values()} - {None}
    return "online" if modes == {"online"} else "offline"


def table_rows(tables: list[Table]) -> tuple[list[str], list[list]]:
    cols = ["policy", "row", "intensity", "success_rate", "ci_low", "ci_high", "episodes", "seeds", "letter"]
    rows = []
    for t in tables:
        for r, name in enumerate(t.row_names):
            for i in t.intensities:
                c = t.cell(r, i)
                if c is None:
                    continue  # never invent a cell
                lo, hi = c.ci
                ref = letter(r, t.n_agents, i) if t.label not in ("los", "random") else None
                rows.append(
                    [t.label, name, i, c.rate, lo, hi, c.n, len(c.seeds), None if ref is None else ref / 100]
                )
    return cols, rows


def log_report(out: Path, tables: list[Table], inputs: Inputs, mode: str = "offline") -> str:
    """Create one `report` run in the sweep group; returns its run dir."""
    if importlib.util.find_spec("wandb") is None:
        raise ConfigError(
            'logging the report to wandb needs the wandb package: pip install "auv-torchrl[wandb]"'
            " (or --wandb-mode disabled)"
        )
    import wandb

    project, group = sweep_group(inputs)
    cols, rows = table_rows(tables)
    run = wandb.init(
        project=project,
        group=group,
        job_type="report",
        name=f"report-{group}",
        mode=mode,
        dir=str(out),
        reinit="create_new",
    )
    try:
        payload = {"table1": wandb.Table(columns=cols, data=rows)}
        for name in ("table1.png", "trajectories.png", "learning_curve.png"):
            if (out / name).is_file():
                payload[name.removesuffix(".png")] = wandb.Image(str(out / name))
        for name in ("episode.gif", "episode.mp4"):
            if (out / name).is_file():
                payload["episode"] = wandb.Video(str(out / name), format=name.rsplit(".", 1)[1])
        run.log(payload)
        for t in tables:
            c = t.cell(t.n_agents, 1.0)
            if c is not None:
                run.summary[f"{t.label}/average_success@1.0"] = c.rate
        return run.dir
    finally:
        run.finish()
