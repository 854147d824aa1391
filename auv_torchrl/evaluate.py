"""auv-eval: evaluate a policy (random | los | checkpoint | pretrained) on held-out routes and seeds, write the
eval JSON.

    auv-eval policy=los current.intensity=0.5 eval.episodes=150 seed=0 eval.output=results/los_0.5.json
    auv-eval policy=pretrained current.intensity=1.0    # the policy shipped in the package (agents/pretrained/)
    python -m auv_torchrl.evaluate policy=checkpoint checkpoint=runs/x/ckpt

Episode k runs on env seed `seed + eval.seed_offset + k` (routes and currents drawn from it), so evaluation
never replays a training episode. A progress bar over the episodes goes to stderr on a terminal (TQDM_DISABLE=1:
none). Bad settings print one message and exit 2, writing nothing.
"""

from __future__ import annotations

import copy
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import hydra  # noqa: E402
from omegaconf import DictConfig, OmegaConf, open_dict  # noqa: E402

from auv_torchrl.config import CONF_DIR, register_configs  # noqa: E402
from auv_torchrl.errors import AUVTorchRLError, CheckpointError, ConfigError  # noqa: E402

POLICY_CHOICES = ("random", "los", "checkpoint", "pretrained")
FROM_FILE = ("checkpoint", "pretrained")  # the policies read from a policy.pt
RUN_DIR_FILE = "eval.json"
# `checkpoint=PATH` on the command line: conf/checkpoint/ is also a config group (training's), so Hydra would
# read it as a group choice; main() passes it on as `+_checkpoint=PATH` (a sweep `a,b` stays a sweep) and
# _app moves it to cfg.checkpoint.
CHECKPOINT_ARG_KEY = "_checkpoint"


def check_config(cfg: DictConfig) -> None:
    """Reject bad settings before any simulation starts (ConfigError / CheckpointError)."""
    if cfg.eval.episodes < 1:
        raise ConfigError(f"eval.episodes must be >= 1, got {cfg.eval.episodes}")
    if cfg.eval.get("intensity") is not None:
        raise ConfigError(
            f"eval.intensity={cfg.eval.intensity} sets the training-time evaluator's current; "
            "auv-eval plays current.intensity"
        )
    if cfg.eval.torch_threads < 1:
        raise ConfigError(f"eval.torch_threads must be >= 1, got {cfg.eval.torch_threads}")
    if cfg.policy not in POLICY_CHOICES:
        raise ConfigError(f"unknown policy {cfg.policy!r}: choose one of {', '.join(POLICY_CHOICES)}")
    if cfg.policy == "pretrained" and cfg.checkpoint:
        raise ConfigError(
            "policy=pretrained is the packaged policy: give checkpoint=PATH with policy=checkpoint"
        )
    if cfg.policy == "checkpoint":
        if not cfg.checkpoint:
            raise ConfigError("policy=checkpoint needs checkpoint=PATH")
        if not Path(cfg.checkpoint).exists():
            raise CheckpointError(f"checkpoint not found: {cfg.checkpoint}")
    if cfg.eval.output is not None and Path(cfg.eval.output).is_dir():
        raise ConfigError(f"eval.output is a directory, expected a file path: {cfg.eval.output}")


def build_env(cfg: DictConfig):
    """The TorchRL env of this evaluation's env and current config (every episode seeds it itself)."""
    from auv_torchrl import make_env

    return make_env(cfg, seed=0)


# env keys a policy's network shape depends on: taken from policy.pt unless given on the command line
CHECKPOINT_ENV_KEYS = ("camera.size", "n_agents", "offsets")


def adopt_checkpoint_env(cfg: DictConfig, explicit: list[str]) -> list[str]:
    """Set the env keys the checkpoint's network was built for (camera size, AUVs), unless overridden.

    Returns the keys adopted. Everything else (thresholds, reward, current) stays the evaluation's own.
    """
    from auv_torchrl.agents.policy_io import read_policy_file

    payload = read_policy_file(cfg.checkpoint)
    spec = payload.get("spec") or {}
    trained = dict((payload.get("meta") or {}).get("env") or {})
    trained.setdefault("camera", {})["size"] = spec.get("image_size")
    trained["n_agents"] = spec.get("n_agents", trained.get("n_agents"))
    if len(trained.get("offsets") or []) != trained["n_agents"]:
        trained.pop("offsets", None)
    given = {o.split("=", 1)[0].lstrip("+~") for o in explicit}
    adopted = []
    for key in CHECKPOINT_ENV_KEYS:
        value = OmegaConf.select(OmegaConf.create(trained), key)
        if value is None or f"env.{key}" in given:
            continue
        if OmegaConf.select(cfg.env, key) != value:
            OmegaConf.update(cfg.env, key, value, merge=False)
            adopted.append(f"env.{key}={value}")
    return adopted


def build_policy(cfg: DictConfig, env, seed: int):
    if cfg.policy in FROM_FILE:
        try:
            from auv_torchrl.agents import load_policy
        except ImportError as exc:
            raise CheckpointError(
                "policy=checkpoint needs auv_torchrl.agents.load_policy, which this install lacks"
            ) from exc
        return load_policy(cfg.checkpoint, env)
    from auv_torchrl.agents.baselines import make_policy

    return make_policy(cfg.policy, env, seed=seed)


def run(cfg: DictConfig, run_dir: str | None = None, explicit: list[str] | None = None) -> dict:
    """Evaluate as configured; returns the eval dict and writes it (eval.output, run_dir/eval.json).

    `explicit`: the command-line overrides; with policy=checkpoint, env keys not among them that the
    network's shape depends on are taken from policy.pt (see adopt_checkpoint_env).
    """
    check_config(cfg)  # before the heavy imports: a bad setting answers in ~1 s
    if cfg.policy == "pretrained":
        from auv_torchrl.agents.pretrained import pretrained_policy

        cfg = copy.deepcopy(cfg)  # the caller's config stays policy=pretrained with no checkpoint
        cfg.checkpoint = str(pretrained_policy())
        if cfg.get("label") is None:
            cfg.label = "pretrained"
    if cfg.policy in FROM_FILE:
        adopted = adopt_checkpoint_env(cfg, explicit or [])
        if adopted:
            print(f"auv-eval: from the checkpoint: {' '.join(adopted)}", flush=True)
    import torch

    from auv_torchrl.evaluation import evaluate_policy, format_table, write_gif, write_json

    seed = int(cfg.seed) + int(cfg.eval.seed_offset)
    threads = torch.get_num_threads()
    torch.set_num_threads(int(cfg.eval.torch_threads))
    try:
        env = build_env(cfg)
        try:
            policy = build_policy(cfg, env, seed)
            start = time.perf_counter()
            frames = [] if cfg.eval.video else None
            stats = evaluate_policy(env, policy, int(cfg.eval.episodes), seed, frames=frames, progress=True)
            wall = time.perf_counter() - start
        finally:
            env.close()
    finally:
        torch.set_num_threads(threads)
    result = {
        "policy": str(cfg.policy),
        "label": None if cfg.get("label") is None else str(cfg.label),
        "intensity": None if cfg.current.intensity is None else float(cfg.current.intensity),
        "episodes": stats["episodes"],
        "seed": int(cfg.seed),
        "route_seeds": "held-out",
        "per_agent": stats["per_agent"],
        "mean_success_rate": stats["mean_success_rate"],
        "end_reasons": stats["end_reasons"],
        "config": OmegaConf.to_container(cfg, resolve=True),
        "episode_example": stats.get("episode_example"),
    }
    for path in [cfg.eval.output, run_dir and str(Path(run_dir) / RUN_DIR_FILE)]:
        if path:
            write_json(result, path)
    if frames:  # eval.video: episode 0 through the AUVs' cameras, beside each JSON
        for path in [cfg.eval.output, run_dir and str(Path(run_dir) / RUN_DIR_FILE)]:
            if path:
                write_gif(frames, Path(path).with_suffix(".gif"))
    print(format_table(result), flush=True)
    print(f"env seeds {seed}..{seed + stats['episodes'] - 1}, {wall:.1f} s", flush=True)
    return result


register_configs()


def eval_task(cfg: DictConfig) -> None:
    """One evaluation (Hydra's task function; module-level, so that launchers can pickle it by name)."""
    from hydra.core.hydra_config import HydraConfig

    if CHECKPOINT_ARG_KEY in cfg:
        with open_dict(cfg):
            value = cfg.pop(CHECKPOINT_ARG_KEY)
        cfg.checkpoint = None if value in (None, "", "null") else str(value)
    try:
        run(cfg, HydraConfig.get().runtime.output_dir, explicit=list(HydraConfig.get().overrides.task))
    except AUVTorchRLError as exc:
        print(f"auv-eval: error: {exc}", file=sys.stderr)
        sys.exit(2)


_app = hydra.main(config_path=str(CONF_DIR), config_name="evaluate", version_base="1.3")(eval_task)


def _precheck(argv: list[str]) -> None:
    from auv_torchrl.config import precheck_overrides

    precheck_overrides(argv, "evaluate", "auv-eval")


def _rewrite_checkpoint_arg(argv: list[str]) -> list[str]:
    """`checkpoint=V` -> `+_checkpoint=V` (the last one given wins); V is quoted when Hydra cannot parse it."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    rest, value = [], None
    for arg in argv:
        if arg.startswith("checkpoint="):
            value = arg.split("=", 1)[1]
        else:
            rest.append(arg)
    if value is None:
        return rest
    try:
        OverridesParser.create().parse_override(f"{CHECKPOINT_ARG_KEY}={value}")
    except Exception:  # a path Hydra's grammar rejects (spaces, brackets): one quoted string
        value = "'" + value.strip("'\"").replace("\\", "\\\\").replace("'", "\\'") + "'"
    return [*rest, f"+{CHECKPOINT_ARG_KEY}={value}"]


def main() -> None:
    sys.argv = [sys.argv[0], *_rewrite_checkpoint_arg(sys.argv[1:])]
    _precheck(sys.argv[1:])
    _app()


if __name__ == "__main__":
    main()
