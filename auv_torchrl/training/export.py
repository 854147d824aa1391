"""A policy.pt from any checkpoint of a run, not only its last: evaluate an earlier point of training.

    python -m auv_torchrl.training.export RUN_DIR/checkpoints/checkpoint-000000230000 OUT_DIR [CKPT OUT ...]
    auv-eval policy=checkpoint checkpoint=OUT_DIR current.intensity=0.5 ...

OUT_DIR gets policy.pt (meta: frames, checkpoint) and the run's config.yaml, so auv-eval and auv-report
treat it like the run at that checkpoint. A RUN_DIR argument exports its newest checkpoint.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from omegaconf import OmegaConf

from auv_torchrl.agents.policy_io import save_policy
from auv_torchrl.errors import CheckpointError
from auv_torchrl.training.builders import make_agents, net_spec
from auv_torchrl.training.checkpoints import checkpoint_frames, load_agents, resolve_resume


def export_policy(checkpoint: str | Path, out_dir: str | Path) -> Path:
    """Write OUT_DIR/policy.pt (the actors of `checkpoint`) and OUT_DIR/config.yaml; nothing on failure."""
    ckpt = resolve_resume(checkpoint)
    cfg_file = ckpt.parent.parent / "config.yaml"  # RUN_DIR/checkpoints/checkpoint-N
    if not cfg_file.is_file():
        raise CheckpointError(f"{ckpt}: no training config at {cfg_file}")
    cfg = OmegaConf.load(cfg_file)
    agents = make_agents(cfg)
    load_agents(agents, ckpt)
    frames = checkpoint_frames(ckpt)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(cfg_file, out / "config.yaml")
    env = OmegaConf.to_container(cfg.env, resolve=True)
    return save_policy(out / "policy.pt", agents.eval_actor, net_spec(cfg),
                       meta={"frames": frames, "checkpoint": str(ckpt), "env": env})  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m auv_torchrl.training.export", description=__doc__.split("\n")[0]
    )
    p.add_argument(
        "pairs",
        nargs="+",
        metavar="CHECKPOINT OUT_DIR",
        help="a checkpoint dir (RUN_DIR/checkpoints/checkpoint-N) or a run dir, then where policy.pt and "
        "config.yaml go; several pairs export in one process (one torch start-up)",
    )
    args = p.parse_args(argv)
    if len(args.pairs) % 2:
        p.error("give CHECKPOINT OUT_DIR pairs: an odd number of paths was given")
    for ckpt, out in zip(args.pairs[::2], args.pairs[1::2], strict=True):
        try:
            path = export_policy(ckpt, out)
        except CheckpointError as exc:
            print(f"export: {exc}", file=sys.stderr)
            return 2
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
