"""Hydra ConfigStore schemas: these dataclasses name and type every key, YAML under conf/ holds every value.

Every field is MISSING here, so a value has one source: its group's YAML (conf/<group>/<option>.yaml), or
conf/config.yaml and conf/evaluate.yaml for the top-level keys. Every group's YAML starts with
`defaults: [base_<group>, _self_]`, so a typo or a wrong type is named at start-up. The env and current schemas
live beside their code (auv_torchrl.sim.config, auv_torchrl.ocean.config); the training groups' schemas are
here, so that composing a config imports nothing from auv_torchrl.training.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from auv_torchrl.ocean.config import CurrentConfig
from auv_torchrl.sim.config import EnvConfig

# the repo's conf/, packaged as auv_torchrl.conf (pyproject.toml), so a wheel composes from inside itself
CONF_DIR = Path(files("auv_torchrl.conf"))


@dataclass
class AlgoConfig:
    name: str = MISSING
    lr: float = MISSING
    batch_size: int = MISSING
    gamma: float = MISSING
    tau: float = MISSING
    alpha_init: float = MISSING
    target_entropy: float | None = MISSING  # None: 0.6 * ln 6 = 1.08 nats, a working value for 6 moves
    min_alpha: float = MISSING  # temperature floor (the paper's target entropy -6 drives alpha here)
    max_alpha: float | None = MISSING  # None: no ceiling
    updates_per_batch: int = MISSING  # gradient steps per collected batch (all agents in one stacked step)
    init_random_frames: int = MISSING  # uniform-random moves before the first update
    front_bias: float = MISSING  # added to the initial `front` logit of every actor (docs/TRAINING.md)
    critic_warmup_updates: int = MISSING  # the run's first N updates train the critics only (warm starts)
    actor_ema: float | None = MISSING  # in [0, 1): the evaluated, exported actors average the learner's


@dataclass
class ModelConfig:
    cnn_channels: list[int] | None = MISSING  # None: [8, 16, 32] (5x5, 3x3, 3x3, stride 2)
    mlp_cells: list[int] | None = MISSING  # None: [128, 128]
    position_scale: float = MISSING  # position x, y metres -> O(1) network inputs
    height_scale: float | None = MISSING  # position z; None: position_scale


@dataclass
class CollectorConfig:
    total_frames: int = MISSING  # env steps (each moves all AUVs)
    frames_per_batch: int = MISSING  # env steps per collected batch, over all workers
    # sync: 1 -> Collector, >= 2 -> MultiSyncCollector; not sync: MultiAsyncCollector
    num_workers: int = MISSING
    # false: workers keep stepping while the learner updates (MultiAsyncCollector; each batch comes from one
    # worker, its policy up to a batch or two behind the learner's); true: workers wait during the updates
    sync: bool = MISSING
    torch_threads: int = MISSING  # intra-op threads of the learner process
    # a curriculum in one run: the first start_frames frames are collected at current.intensity=start_intensity
    # (fixed, no intensity_range), the rest at current.*; evaluation uses current.* (or eval.intensity)
    start_intensity: float | None = MISSING
    start_frames: int = MISSING
    # the chance that a training episode's current has v (north) negated (current.flip_v_prob in the workers
    # only): each outer AUV then also trains on the side the current comes from; evaluation never flips
    flip_current_v: float = MISSING
    policy_device: str = MISSING  # the collectors' and evaluator's policy copy (cpu | cuda | cuda:N)
    backend: str = (
        MISSING  # local: the collectors above, in this machine's processes; ray: torchrl's RayCollector
    )
    envs_per_worker: int = MISSING  # backend=ray: envs in each remote collector


@dataclass
class RayConfig:
    address: str | None = (
        MISSING  # None: a private local Ray instance for the run; auto or HOST:PORT: a cluster
    )
    num_cpus_per_worker: float = MISSING  # CPUs Ray reserves for each remote collector


@dataclass
class BufferConfig:
    size: int = MISSING  # transitions
    compact: bool = MISSING  # store each image once (see auv_torchrl/training/replay.py)
    scratch_dir: str | None = MISSING  # None: <run dir>/replay


@dataclass
class LoggerConfig:
    backend: str = MISSING  # csv | wandb | tensorboard
    project: str = MISSING
    group: str | None = MISSING  # None: the sweep (multirun) directory name, if any
    mode: str = MISSING  # wandb mode, set per job and restored afterwards
    log_every_frames: int = MISSING


@dataclass
class CheckpointConfig:
    every_frames: int = MISSING
    keep: int = MISSING
    save_buffer: bool = MISSING


@dataclass
class EvalConfig:
    episodes: int = MISSING
    every_frames: int = MISSING
    output: str | None = MISSING
    seed_offset: int = MISSING  # eval seeds/routes never overlap training ones
    video: bool = MISSING
    torch_threads: int = MISSING  # auv-eval's intra-op threads: an episode is single-threaded work
    intensity: float | None = MISSING  # training: the evaluator's current (m/s); None: the run's own


SELECTIONS = ("none", "policy", "agent")  # the final policy | the best kept checkpoint | the best one per AUV
JOB_POLICIES = ("sac", "los", "random")  # train, choose, evaluate | a baseline: evaluation only


@dataclass
class RecipeConfig:
    """What one job of a sweep does (auv_torchrl/training/recipe.py): train (warm-started from a shared start
    stage or not), choose its policy on validation episodes, evaluate it on the Table 1 episodes."""

    name: str = MISSING
    policy: str = MISSING  # JOB_POLICIES
    start_intensity: float | None = MISSING  # the shared start stage's current (m/s); None: no start stage
    start_frames: int = MISSING  # the start stage's frames
    warm_frames: int | None = MISSING  # with a start stage: the job's own frames, warm-started from it
    warmup_updates: int = MISSING  # a warm start's first updates train the critics only
    flip: float = MISSING  # every stage's collector.flip_current_v
    select: str = MISSING  # SELECTIONS
    val_episodes: int = MISSING  # validation episodes per candidate checkpoint and intensity (select != none)
    start_val_episodes: int | None = MISSING  # the start stage's choice instead; None: val_episodes
    val_intensities: list[float] | None = MISSING  # where candidates are validated; None: the job's intensity
    val_seed_offset: int = MISSING  # their env seeds: seed + val_seed_offset + k, away from Table 1's
    keep: int = MISSING  # kept checkpoints of every stage (checkpoint.keep): the selection's candidates
    warm_keep: int | None = MISSING  # the warm-started job's kept checkpoints instead; None: keep
    stage_candidates: bool = MISSING  # with a start stage: its kept checkpoints are candidates too
    warm_actor_ema: float | None = MISSING  # the warm-started job's algo.actor_ema instead; None: algo's
    warm_algo: dict[str, Any] = MISSING  # algo keys the warm-started job sets instead ({}: none)
    episodes: int = MISSING  # Table 1 episodes at the job's intensity (eval/table1.json); 0: none
    # where the chosen policy plays its Table 1 episodes (eval/table1_i<X>.json each); None: the job's intensity
    eval_intensities: list[float] | None = MISSING
    stage_dir: str | None = MISSING  # the start stages' cache; None: stages/ beside the job dir
    eval_workers: int = MISSING  # processes that play the validation and Table 1 evaluations side by side


@dataclass
class TrainConfig:
    seed: int = MISSING
    device: str = MISSING  # the learner's: auto (cuda when available, else cpu) | cpu | cuda | cuda:N
    resume: str | None = MISSING
    init_from: str | None = MISSING  # a fresh run starts from this run's agents (warm start, curriculum)
    env: EnvConfig = MISSING
    current: CurrentConfig = MISSING
    algo: AlgoConfig = MISSING
    model: ModelConfig = MISSING
    collector: CollectorConfig = MISSING
    ray: RayConfig = MISSING
    buffer: BufferConfig = MISSING
    eval: EvalConfig = MISSING
    logger: LoggerConfig = MISSING
    checkpoint: CheckpointConfig = MISSING
    recipe: RecipeConfig = MISSING


@dataclass
class EvaluateConfig:
    seed: int = MISSING
    policy: str = MISSING  # random | los | checkpoint | pretrained
    checkpoint: str | None = MISSING
    label: str | None = MISSING  # auv-report's row group for this result; None: from the policy and its run
    env: EnvConfig = MISSING
    current: CurrentConfig = MISSING
    eval: EvalConfig = MISSING
    extra: dict[str, Any] = MISSING


_GROUPS = {
    "env": EnvConfig,
    "current": CurrentConfig,
    "algo": AlgoConfig,
    "model": ModelConfig,
    "collector": CollectorConfig,
    "ray": RayConfig,
    "buffer": BufferConfig,
    "eval": EvalConfig,
    "logger": LoggerConfig,
    "checkpoint": CheckpointConfig,
    "recipe": RecipeConfig,
}

_registered = False


def register_configs() -> None:
    """Register every schema once (idempotent; call before hydra.main or compose)."""
    global _registered
    if _registered:
        return
    cs = ConfigStore.instance()
    for group, node in _GROUPS.items():
        cs.store(group=group, name=f"base_{group}", node=node)
    cs.store(name="base_train", node=TrainConfig)
    cs.store(name="base_evaluate", node=EvaluateConfig)
    from hydra_plugins.auv_torchrl_launcher import register as register_launcher

    register_launcher()
    _registered = True


def compose(overrides: list[str] | tuple[str, ...] = (), config_name: str = "config"):
    """Compose conf/<config_name>.yaml with overrides, outside any Hydra app (tests, notebooks, workers)."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    register_configs()
    if GlobalHydra.instance().is_initialized():
        return hydra_compose(config_name=config_name, overrides=list(overrides))
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return hydra_compose(config_name=config_name, overrides=list(overrides))


def precheck_overrides(argv: list[str], config_name: str, prog: str) -> list:
    """Compose a CLI's overrides before Hydra runs: a typo or wrong type exits 2 with one line. Returns the
    composed configs: one, or with -m/--multirun one per job of the sweep (its overrides' cartesian product);
    none where other Hydra flags (--help, --cfg, ...) leave the composing to Hydra."""
    import itertools
    import sys

    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    multirun = any(a in ("-m", "--multirun") for a in argv)
    argv = [a for a in argv if a not in ("-m", "--multirun")]
    if any(a.startswith("-") for a in argv):
        return []  # Hydra's other flags: Hydra handles those itself
    overrides = [a for a in argv if not a.startswith(("hydra.", "hydra/", "+hydra", "~hydra"))]
    try:
        jobs = [overrides]
        if multirun:
            parsed = OverridesParser.create().parse_overrides(overrides)
            choices = [
                [f"{o.get_key_element()}={v}" for v in o.sweep_string_iterator()]
                if o.is_sweep_override() else [o.input_line]
                for o in parsed
            ]  # fmt: skip
            jobs = [list(job) for job in itertools.product(*choices)]
        return [compose(job, config_name=config_name) for job in jobs]
    except (HydraException, OmegaConfBaseException, ValueError) as exc:
        cause = f" ({exc.__cause__})" if exc.__cause__ is not None else ""
        print(f"{prog}: error: {exc}{cause}", file=sys.stderr)
        sys.exit(2)
