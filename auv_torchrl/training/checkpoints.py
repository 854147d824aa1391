"""A training job's checkpoints (torchrl.checkpoint): what each holds, finding the one to resume, loading agents."""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig, OmegaConf
from torchrl.checkpoint import Checkpoint, GlobalRNGState, RunCheckpointer

from auv_torchrl.errors import CheckpointError


def read_logger_state(resume_path: str | Path | None) -> dict | None:
    """The logger's state saved in the checkpoint to resume, if it holds one; CheckpointError on a bad one."""
    if resume_path is None:
        return None
    try:
        if "logger" in Checkpoint.manifest(resume_path)["components"]:
            return Checkpoint.read_component(resume_path, "logger")
    except Exception as exc:
        raise CheckpointError(f"checkpoint {resume_path} is missing or corrupt: {exc}") from None
    return None


def make_checkpointer(
    cfg: DictConfig, agents, state: dict, replay, logger, ckpt_dir: Path, resume_path: str | Path | None
) -> RunCheckpointer:
    """The run's rotating checkpoints in `ckpt_dir`: config, agents, their optimizers, `state` (the run's
    counters), the global RNG, the replay (with checkpoint.save_buffer; else only in a checkpoint written on
    preemption, `runner.exclude` emptied), and the logger. With `resume_path`, everything in it is restored."""
    ckpt = Checkpoint(
        config=OmegaConf.to_container(cfg, resolve=False),
        agents=agents,
        **agents.optimizers,
        run_state=state,
        rng=GlobalRNGState(),
    )
    ckpt.register("replay_buffer", replay)  # without checkpoint.save_buffer only in a preemption's checkpoint
    if logger is not None:
        ckpt.register("logger", logger)
    runner = RunCheckpointer(
        ckpt,
        directory=ckpt_dir,
        interval=int(cfg.checkpoint.every_frames),
        keep_last=int(cfg.checkpoint.keep),
        exclude=() if bool(cfg.checkpoint.save_buffer) else ("replay_buffer",),
        resume_path=resume_path,
        optional=("logger", "replay_buffer"),
    )
    if resume_path is not None:
        try:
            runner.restore(map_location=agents.device)
        except Exception as exc:
            raise CheckpointError(f"cannot restore checkpoint {runner.resume_path}: {exc}") from None
        runner.rotation.directory = ckpt_dir  # keep saving in this run's checkpoints/
    return runner


def checkpoint_frames(path: Path) -> int | None:
    """The frames a rotation entry (checkpoint-000000230000) was written at, or None."""
    suffix = path.name.rsplit("-", 1)[-1]
    return int(suffix) if suffix.isdigit() else None


def drop_off_schedule(ckpt_dir: Path, every: int) -> None:
    """Remove the checkpoints not on a multiple of `every` frames (written on preemption), so that the kept
    ones, the recipes' candidates, are the same whether or when a run was interrupted."""
    import shutil

    for entry in ckpt_dir.glob("checkpoint-*"):
        frames = checkpoint_frames(entry)
        if frames is not None and frames % every:
            shutil.rmtree(entry, ignore_errors=True)


def newest_checkpoint(run_dir: Path) -> Path | None:
    """The checkpoint a job resumes from (resolve_resume), or None where the run has none yet."""
    return resolve_resume(run_dir) if any((run_dir / "checkpoints").glob("checkpoint-*")) else None


def resolve_resume(path: str | Path) -> Path:
    """RUN_DIR (or its checkpoints/, or one checkpoint) -> the newest checkpoint; CheckpointError naming a missing
    or corrupt one (a corrupt newest checkpoint is an error, not silently skipped)."""
    p = Path(path)
    if Checkpoint.is_checkpoint(p):
        return p
    for rot in (p / "checkpoints", p):
        if not rot.is_dir():
            continue
        entries = sorted(c for c in rot.iterdir() if c.name.startswith("checkpoint-"))
        if not entries:
            continue
        newest = entries[-1]
        try:
            Checkpoint.manifest(newest)
        except Exception as exc:
            raise CheckpointError(f"checkpoint {newest} is corrupt: {exc}") from None
        return newest
    raise CheckpointError(f"no checkpoint found at {p} (expected {p / 'checkpoints'})")


def load_agents(agents, path: str | Path) -> Path:
    """Load the agents (networks, target critics, temperatures) of a checkpoint into `agents`; optimizers, replay
    and counters are not touched. `path`: a run dir, its checkpoints/ or one checkpoint. Returns the checkpoint;
    CheckpointError names a missing, unreadable or ill-fitting one (callers prefix the key that asked)."""
    ckpt = resolve_resume(path)
    try:
        state = Checkpoint.read_component(ckpt, "agents", map_location="cpu")  # load_state_dict moves it
    except Exception as exc:
        raise CheckpointError(f"cannot read the agents of {ckpt}: {exc}") from None
    try:
        agents.load_state_dict(agents.fit_state(state))
    except RuntimeError as exc:  # missing keys or other shapes: another camera size, AUV count or model
        first = str(exc).strip().splitlines()
        detail = "; ".join(line.strip() for line in first[1:3]) or first[0]
        raise CheckpointError(
            f"the agents of {ckpt} do not fit this run's networks "
            f"(env.camera.size, env.n_agents and model.* must match): {detail}"
        ) from None
    return ckpt


def load_init_agents(agents, path: str | Path) -> Path:
    """`init_from`: another run's agents into a fresh run (load_agents, errors prefixed `init_from:`)."""
    try:
        return load_agents(agents, path)
    except CheckpointError as exc:
        raise CheckpointError(f"init_from: {exc}") from None
