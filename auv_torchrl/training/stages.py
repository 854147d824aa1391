"""The start stage a sweep's jobs share: trained once, cached under a hash of its config, built under a file lock.

Every job of a seed asks for the same stage (the recipe's start intensity and frames, the job's other settings).
The first to ask builds it in STAGE_DIR/<hash>/ while holding STAGE_DIR/<hash>.lock; the others wait on the lock
and reuse it. A stage is finished only once its stage.json is there: a builder that dies (the lock goes with its
process) leaves checkpoints that the next builder resumes, never a stage that a job would read.
"""

from __future__ import annotations

import copy
import hashlib
import json
from pathlib import Path

from filelock import FileLock, Timeout
from omegaconf import DictConfig, OmegaConf

from auv_torchrl.training.checkpoints import newest_checkpoint, resolve_resume
from auv_torchrl.training.choose import export_kept, validate
from auv_torchrl.training.progress import write_json
from auv_torchrl.training.select import best_whole

STAGE_FILE = "stage.json"


def stage_config(cfg: DictConfig) -> DictConfig:
    """The start stage's training config: the job's, at recipe.start_intensity for recipe.start_frames, from
    scratch, without its replay in the checkpoints (the warm starts begin with a fresh buffer), its choice
    on recipe.start_val_episodes (if set) validation episodes."""
    s = copy.deepcopy(cfg)
    s.current.intensity, s.current.intensity_range = float(cfg.recipe.start_intensity), None
    s.collector.total_frames = int(cfg.recipe.start_frames)
    s.init_from, s.resume = None, None
    s.algo.critic_warmup_updates = 0
    s.checkpoint.save_buffer = False
    if cfg.recipe.start_val_episodes is not None:  # under the key the stage's hash has always read
        s.recipe.val_episodes = int(cfg.recipe.start_val_episodes)
    return s


def stage_key(stage: DictConfig) -> str:
    """A hash of what makes the stage: its training config but the logger, and the rule that picks its start."""
    train = OmegaConf.to_container(stage, resolve=True)
    train.pop("logger", None)
    for group, key in (("eval", "intensity"), ("algo", "actor_ema")):  # unset: the hash from before the key
        if key in train.get(group, {}) and train[group][key] is None:
            train[group].pop(key)
    recipe = train.pop("recipe")
    choice = {k: recipe[k] for k in ("select", "val_episodes", "val_seed_offset")}
    text = json.dumps({"train": train, "choice": choice}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def start_stage(cfg: DictConfig, root: Path, train) -> dict:
    """The finished stage for this job (STAGE_DIR/<hash>/stage.json's content), built first if need be by
    `train(stage_cfg, run_dir, resume_path)`."""
    stage = stage_config(cfg)
    key = stage_key(stage)
    run_dir = root / key
    if (run_dir / STAGE_FILE).is_file():
        return _read(run_dir)
    root.mkdir(parents=True, exist_ok=True)
    lock = FileLock(root / f"{key}.lock")
    try:
        lock.acquire(timeout=0)
    except Timeout:
        print(f"auv-train: waiting for start stage {run_dir} (another job is building it)", flush=True)
        lock.acquire()
    try:
        if not (run_dir / STAGE_FILE).is_file():
            _build(stage, run_dir, train)
    finally:
        lock.release()
    return _read(run_dir)


def _build(stage: DictConfig, run_dir: Path, train) -> None:
    if not (run_dir / "policy.pt").is_file():
        resume = newest_checkpoint(run_dir)
        print(f"auv-train: start stage in {run_dir} ({'resumed' if resume else 'new'})", flush=True)
        train(stage, run_dir, resume)
    start = resolve_resume(run_dir)  # the newest kept checkpoint, unless the recipe chooses on validation
    candidates = export_kept(run_dir)
    if stage.recipe.select != "none":
        inten = float(stage.recipe.start_intensity)
        results = validate(stage, [(c, inten, c / f"validation_i{inten}.json") for c in candidates])
        start = run_dir / "checkpoints" / best_whole(results).name
    write_json(run_dir / STAGE_FILE, {"start": str(start), "candidates": [str(c) for c in candidates]})


def _read(run_dir: Path) -> dict:
    data = json.loads((run_dir / STAGE_FILE).read_text())
    return {"dir": run_dir, "start": Path(data["start"]), "candidates": [Path(c) for c in data["candidates"]]}
