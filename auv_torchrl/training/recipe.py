"""One job of a sweep, self-contained, as its recipe (conf/recipe/) says: train, choose, evaluate.

With recipe.start_intensity the job's agents start from the shared start stage (training/stages.py): its kept
checkpoint best on validation at the start intensity (recipe.select != none) or its last. The job then trains
recipe.warm_frames at its own current.intensity (critics first, recipe.warmup_updates), or, without a start stage,
collector.total_frames from scratch. recipe.select picks the policy among the stage's (unless
recipe.stage_candidates is false) and the job's kept checkpoints on recipe.val_episodes validation episodes at
the job's intensity (or at each of recipe.val_intensities, scored by the mean); recipe.episodes Table 1
episodes of it go to JOB_DIR/eval/table1.json (the eval JSON), or with recipe.eval_intensities to
eval/table1_i<X>.json at each. A los or random job (recipe.policy) only evaluates.

The job dir holds job.yaml, the job's config. Run again with the same config, a finished job (its table1.json,
or its policy.pt where recipe.episodes is 0) is skipped and an unfinished one resumes from its last checkpoint;
with another config the job dir is refused.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import yaml
from filelock import FileLock, Timeout
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import ValidationError

from auv_torchrl.config import JOB_POLICIES, SELECTIONS
from auv_torchrl.errors import ConfigError
from auv_torchrl.training.checkpoints import newest_checkpoint
from auv_torchrl.training.choose import choose, evaluate_all, export_kept, validate
from auv_torchrl.training.stages import start_stage

JOB_FILE = "job.yaml"
TABLE1 = Path("eval") / "table1.json"


def run_job(cfg: DictConfig, job_dir: str | Path) -> dict:
    """The job in `job_dir`; returns its summary (training's, with "table1" the eval JSONs' paths if any)."""
    from auv_torchrl.training.experiment import train

    job, r = Path(job_dir), cfg.recipe
    stage_root = Path(r.stage_dir) if r.stage_dir else job.parent / "stages"
    claim(job, cfg)
    lock = FileLock(job / ".job.lock")  # held while the job runs: a second process on this job dir is refused
    try:
        lock.acquire(timeout=0)
    except Timeout:
        raise ConfigError(f"{job} is being run by another process (its .job.lock is held)") from None
    try:
        return _run(cfg, job, r, stage_root, train)
    finally:
        lock.release()


def table1_files(cfg: DictConfig, job: Path) -> dict[float, Path]:
    """The job's Table 1 results by intensity: eval/table1.json, or eval/table1_i<X>.json for each of
    recipe.eval_intensities."""
    if cfg.recipe.eval_intensities is None:
        return {float(cfg.current.intensity): job / TABLE1}
    return {float(x): job / "eval" / f"table1_i{float(x)}.json" for x in cfg.recipe.eval_intensities}


def _run(cfg: DictConfig, job: Path, r, stage_root: Path, train) -> dict:
    tables = table1_files(cfg, job)
    done = {"run_dir": str(job), "table1": [str(p) for p in tables.values()]}
    if r.episodes and all(p.is_file() for p in tables.values()):
        print(f"auv-train: {', '.join(done['table1'])} there: the job is finished", flush=True)
        return {**done, "skipped": True}
    if r.policy != "sac":
        missing = [(i, out) for i, out in tables.items() if not out.is_file()]
        evaluate_all(cfg, [(str(r.policy), i, r.episodes, cfg.eval.seed_offset, out) for i, out in missing])
        return done

    def tagged(stage_name):
        tags = (
            f"intensity={cfg.current.intensity}",
            f"seed={cfg.seed}",
            f"recipe={r.name}",
            f"stage={stage_name}",
        )
        return lambda c, d, resume: train(c, d, resume, tags=tags)

    stage = None if r.start_intensity is None else start_stage(cfg, stage_root, tagged("start"))
    summary = {"run_dir": str(job)}
    if not (job / "policy.pt").is_file():
        resume = newest_checkpoint(job)
        summary = tagged("warm" if stage else "train")(job_config(cfg, stage), job, resume)
    if not r.episodes and r.select == "none":
        return summary
    policy = job
    if r.select != "none":
        policy = choose(cfg, validation(cfg, job, stage), job / "chosen")
    if r.episodes:
        label = "sac" if r.name == "plain" else f"sac-{r.name}"  # auv-report's row group
        missing = [(i, out) for i, out in tables.items() if not out.is_file()]
        seeds = cfg.eval.seed_offset
        evaluate_all(cfg, [("checkpoint", i, r.episodes, seeds, out, policy, label) for i, out in missing])
        summary["table1"] = done["table1"]
    return summary


def check_recipe(cfg: DictConfig, devices: bool = True) -> None:
    """ConfigError naming the first recipe setting that contradicts another; then every stage's training
    config through check_config (`devices`: also that this machine has the devices named). At start-up,
    before anything is written."""
    from auv_torchrl.training.stages import stage_config
    from auv_torchrl.training.validate import check_config

    r, staged = cfg.recipe, cfg.recipe.start_intensity is not None
    checks = [
        (r.policy in JOB_POLICIES, f"recipe.policy must be one of {' | '.join(JOB_POLICIES)}, got {r.policy!r}"),
        (r.select in SELECTIONS, f"recipe.select must be one of {' | '.join(SELECTIONS)}, got {r.select!r}"),
        (r.episodes >= 0, f"recipe.episodes must be >= 0 (0: no Table 1 evaluation), got {r.episodes}"),
        (r.policy == "sac" or r.episodes >= 1, f"recipe.policy={r.policy} is evaluation only: it needs recipe.episodes >= 1"),
        (r.select == "none" or r.val_episodes >= 1, f"recipe.select={r.select} needs recipe.val_episodes >= 1"),
        (r.val_intensities is None or len(r.val_intensities) >= 1, "recipe.val_intensities: give a list of m/s, or null"),
        (r.eval_intensities is None or len(r.eval_intensities) >= 1, "recipe.eval_intensities: give a list of m/s, or null"),
        (r.keep >= 1, f"recipe.keep must be >= 1, got {r.keep}"),
        (r.start_val_episodes is None or r.start_val_episodes >= 1,
         f"recipe.start_val_episodes must be >= 1 or null, got {r.start_val_episodes}"),
        (staged or r.start_val_episodes is None,
         "recipe.start_val_episodes needs recipe.start_intensity (it is for the start stage's choice)"),
        (r.warm_keep is None or r.warm_keep >= 1, f"recipe.warm_keep must be >= 1 or null, got {r.warm_keep}"),
        (staged or r.warm_keep is None, "recipe.warm_keep needs recipe.start_intensity (it is for the warm starts)"),
        (staged or r.stage_candidates, "recipe.stage_candidates=false needs recipe.start_intensity (a stage)"),
        (r.select != "none" or r.stage_candidates, "recipe.stage_candidates=false needs recipe.select != none"),
        (staged or r.warm_actor_ema is None,
         "recipe.warm_actor_ema needs recipe.start_intensity (it is for the warm starts)"),
        (staged or not r.warm_algo, "recipe.warm_algo needs recipe.start_intensity (it is for the warm starts)"),
        (not (set(r.warm_algo) - set(cfg.algo)),
         f"recipe.warm_algo: {', '.join(sorted(set(r.warm_algo) - set(cfg.algo)))} not an algo key"),
        (r.warm_actor_ema is None or "actor_ema" not in r.warm_algo,
         "recipe.warm_actor_ema and recipe.warm_algo.actor_ema: set one"),
        (r.eval_workers >= 1, f"recipe.eval_workers must be >= 1, got {r.eval_workers}"),
        (staged or r.start_frames == 0, "recipe.start_frames needs recipe.start_intensity (the start stage's current)"),
        (staged or r.warm_frames is None, "recipe.warm_frames needs recipe.start_intensity (a warm start from the stage)"),
        (staged or r.warmup_updates == 0, "recipe.warmup_updates needs recipe.start_intensity (it is for the warm starts)"),
        (not staged or r.start_frames >= 1, "recipe.start_intensity needs recipe.start_frames >= 1"),
        (not staged or (r.warm_frames or 0) >= 1, "recipe.start_intensity needs recipe.warm_frames >= 1 (each job's own frames)"),
        (not staged or not cfg.init_from, "init_from and recipe.start_intensity both give the job's start: set one"),
        (not staged or cfg.collector.start_intensity is None,
         "collector.start_intensity (a start stage inside one run) and recipe.start_intensity (a shared one): set one"),
        (cfg.collector.flip_current_v == r.flip,
         f"collector.flip_current_v={cfg.collector.flip_current_v} contradicts recipe.flip={r.flip}: set recipe.flip"),
        (cfg.checkpoint.keep == r.keep,
         f"checkpoint.keep={cfg.checkpoint.keep} contradicts recipe.keep={r.keep}: set recipe.keep"),
    ]  # fmt: skip
    for ok, msg in checks:
        if not ok:
            raise ConfigError(msg)
    if r.policy == "sac":
        check_config(cfg if not staged else stage_config(cfg), devices=devices)
        check_config(job_config(cfg, {"start": "stage"} if staged else None), devices=devices)


def job_config(cfg: DictConfig, stage: dict | None) -> DictConfig:
    """The job's training config: a warm start from the stage, or the job's own config as it is."""
    if stage is None:
        return cfg
    c = copy.deepcopy(cfg)
    c.init_from = str(stage["start"])
    c.collector.total_frames = int(cfg.recipe.warm_frames)
    c.algo.critic_warmup_updates = int(cfg.recipe.warmup_updates)
    if cfg.recipe.warm_keep is not None:
        c.checkpoint.keep = int(cfg.recipe.warm_keep)
    ema = {} if cfg.recipe.warm_actor_ema is None else {"actor_ema": float(cfg.recipe.warm_actor_ema)}
    for key, value in {**cfg.recipe.warm_algo, **ema}.items():
        try:
            c.algo[key] = value
        except ValidationError as exc:
            raise ConfigError(
                f"recipe.warm_algo.{key}={value!r} is no value of algo.{key}: {str(exc).splitlines()[0]}"
            ) from None
    return c


def validation(cfg: DictConfig, job: Path, stage: dict | None) -> list[Path]:
    """Validation results of every candidate at the job's intensity (or at each of recipe.val_intensities): the
    stage's kept checkpoints (unless recipe.stage_candidates is false), then the job's. Those of the stage are
    written in the job dir (JOB/select/stage-<checkpoint>.json; with val_intensities
    stage-<checkpoint>_i<X>.json): jobs only read the stage, except that at its own intensity its results are
    there already (used when the stage's choice played recipe.val_episodes)."""
    given = cfg.recipe.val_intensities
    intensities = [float(cfg.current.intensity)] if given is None else [float(x) for x in given]
    start_eps = cfg.recipe.start_val_episodes
    same_episodes = start_eps is None or int(start_eps) == int(cfg.recipe.val_episodes)
    wanted = []
    kept = export_kept(job)
    for inten in intensities:
        for cand in stage["candidates"] if stage and cfg.recipe.stage_candidates else []:
            own = cand / f"validation_i{inten}.json"
            name = f"stage-{cand.name}" + ("" if given is None else f"_i{inten}")
            reuse = same_episodes and own.is_file()
            wanted.append((cand, inten, own if reuse else job / "select" / f"{name}.json"))
        wanted += [(cand, inten, cand / f"validation_i{inten}.json") for cand in kept]
    return validate(cfg, wanted)


def claim(job: Path, cfg: DictConfig) -> None:
    """JOB_DIR/job.yaml: written by the job's first start; a later start must bring the same config. A dir
    with checkpoints but no job.yaml (a run started otherwise) is not taken over."""
    mine = OmegaConf.to_container(cfg, resolve=True)
    path = job / JOB_FILE
    if not path.is_file() and any((job / "checkpoints").glob("checkpoint-*")):
        raise ConfigError(
            f"{job} holds a training run that was not started as a job (no {JOB_FILE}): continue it with "
            f"auv-train resume={job}, or give another run dir"
        )
    if path.is_file():
        theirs = yaml.safe_load(path.read_text())
        diff = sorted(_diff(mine, theirs))
        if diff:
            raise ConfigError(
                f"{job} holds a job of another config ({', '.join(diff[:4])}{', ...' if len(diff) > 4 else ''} "
                f"differ): give another hydra.sweep.dir, or remove that job dir to start it again"
            )
        return
    job.mkdir(parents=True, exist_ok=True)
    tmp = job / f".{JOB_FILE}.tmp"
    tmp.write_text(yaml.safe_dump(mine, sort_keys=False))
    tmp.replace(path)


def _diff(mine, saved, prefix: str = "") -> list[str]:
    """The dotted keys whose values differ; a key the saved job lacks (the schema grew since) is no
    difference, as with a resume (train.with_new_keys)."""
    if isinstance(mine, dict) and isinstance(saved, dict):
        out = []
        for k in sorted(set(mine) | set(saved)):
            if k in saved:
                out += _diff(mine.get(k), saved[k], f"{prefix}{k}.")
        return out
    return [] if json.dumps(mine) == json.dumps(saved) else [prefix.rstrip(".")]
