"""Ship a chosen policy with the package: its policy.pt and training config.yaml into auv_torchrl/agents/pretrained/,
with SOURCE.json saying what made it (the training commit and command, frames, the choice).

    python -m auv_torchrl.training.ship POLICY_DIR --commit SHA --command "auv-train experiment=robust seed=0" \\
        --chosen "the kept checkpoint best on validation over 0.25/0.5/0.75/1.0 m/s"

POLICY_DIR is an export (training/export.py) or a run dir: policy.pt and config.yaml. Paths under the folder two
levels above it (a job's sweep dir, for JOB/chosen) are written relative to that folder: SOURCE.json's actors and
config.yaml's init_from, e.g. "stages/<hash>/select/checkpoint-000000220000/policy.pt". All three are written to
temporary names first; the old SOURCE.json goes, then each is renamed into place, SOURCE.json last, so the
package never holds a SOURCE.json of other files.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import sys
from pathlib import Path

from omegaconf import OmegaConf

from auv_torchrl.agents.policy_io import read_policy_file
from auv_torchrl.agents.pretrained import PRETRAINED_DIR
from auv_torchrl.errors import CheckpointError


def ship(policy_dir: str | Path, commit: str, command: str, chosen: str, dest: Path = PRETRAINED_DIR) -> dict:
    src = Path(policy_dir)
    if not re.fullmatch(r"[0-9a-f]{40}", commit):
        raise CheckpointError(f"ship: --commit must be a full 40-hex git commit, got {commit!r}")
    payload = read_policy_file(src / "policy.pt")
    cfg_file = src / "config.yaml"
    if not cfg_file.is_file():
        raise CheckpointError(f"ship: no training config at {cfg_file}")
    root = src.resolve().parent.parent
    config = OmegaConf.to_container(OmegaConf.load(cfg_file))
    config["init_from"] = _relative(config.get("init_from"), root)
    meta = payload.get("meta", {})
    source = {
        "commit": commit,
        "command": command,
        "chosen": chosen,
        "frames": meta.get("frames"),  # None for a composed policy: its actors say where each comes from
        "checkpoint": meta.get("checkpoint"),
        "actors": [_relative(a.get("policy"), root) for a in meta.get("selected", [])],
        "config": config,
    }
    dest.mkdir(parents=True, exist_ok=True)
    writes = (
        ("policy.pt", lambda p: shutil.copyfile(src / "policy.pt", p)),
        ("config.yaml", lambda p: OmegaConf.save(OmegaConf.create(config), p)),
        ("SOURCE.json", lambda p: p.write_text(json.dumps(source, indent=2) + "\n")),
    )
    tmps = {name: dest / f".{name}.tmp" for name, _ in writes}
    try:
        for name, write in writes:
            write(tmps[name])
        (dest / "SOURCE.json").unlink(missing_ok=True)  # no SOURCE.json beside other files meanwhile
        for name, _ in writes:
            os.replace(tmps[name], dest / name)
    finally:
        for tmp in tmps.values():
            tmp.unlink(missing_ok=True)
    return source


def _relative(path: str | None, root: Path) -> str | None:
    """`path` relative to `root` where it lies under it; any other value as it is."""
    if not path or not Path(path).is_absolute():
        return path
    p = Path(path).resolve()
    return str(p.relative_to(root)) if p.is_relative_to(root) else path


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m auv_torchrl.training.ship", description=__doc__.split("\n")[0]
    )
    p.add_argument("policy_dir", help="an export or run dir: policy.pt and config.yaml")
    p.add_argument("--commit", required=True, help="the git commit the policy was trained at (40 hex)")
    p.add_argument("--command", required=True, help="the command that trained it")
    p.add_argument("--chosen", required=True, help="the rule that chose this checkpoint")
    p.add_argument("--dest", type=Path, default=PRETRAINED_DIR, help="default: the package's pretrained/")
    args = p.parse_args(argv)
    try:
        source = ship(args.policy_dir, args.commit, args.command, args.chosen, args.dest)
    except CheckpointError as exc:
        print(exc, file=sys.stderr)
        return 2
    what = f"{source['frames']} frames" if source["frames"] is not None else f"{len(source['actors'])} actors"
    print(f"shipped {what} of {args.commit[:8]} into {args.dest}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
