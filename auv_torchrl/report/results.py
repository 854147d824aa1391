"""Find and validate eval JSON (docs/ARCHITECTURE.md) and training run dirs for `auv-report`.

Discovery rules (docs/REPORTING.md):
- a file argument must be eval JSON;
- in a directory, every `*.json` outside hidden dirs, `wandb/` and the report's own output dir is read;
  one that carries an eval key (`per_agent`, `mean_success_rate`) must follow the schema in full, others
  are ignored; `eval/step_<frames>.json` files are learning-curve points of the run dir above `eval/`.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from auv_torchrl.errors import ReportError
from auv_torchrl.eval_schema import END_REASONS, TOP_KEYS

EVAL_KEYS = ("per_agent", "mean_success_rate")
STEP_RE = re.compile(r"^step_(\d+)\.json$")
# no Table 1 eval JSON in these (select/: launch SELECT=1's exported checkpoints and their validation episodes)
SKIP_DIRS = {"wandb", "__pycache__", "checkpoints", "replay", "logs", "select"}
BASELINES = ("los", "random")


@dataclass
class EvalResult:
    path: Path
    policy: str
    label: str  # the policy's row group in the report: "sac", "sac-robust", "los", "random", ...
    intensity: float
    episodes: int
    seed: int | None
    successes: list[int]  # per agent, out of `episodes`
    mean_success_rate: float
    frames: int | None = None
    episode_example: dict[str, Any] | None = None
    run_dir: Path | None = None
    train_cfg: dict[str, Any] | None = None
    intensity_range: list[float] | None = None  # a curve point of a domain-randomised run ([] if unstated)
    end_reasons: list[dict[str, int]] | None = None  # per agent: success/collision/lost/timeout counts
    train_seconds: float | None = None  # a curve point: the run's training wall time at its weights
    raw: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def n_agents(self) -> int:
        return len(self.successes)


@dataclass
class Inputs:
    results: list[EvalResult]  # final evaluations (the table's cells)
    curves: dict[Path, list[EvalResult]]  # run dir -> eval/step_<frames>.json points, sorted by frames
    runs: dict[Path, dict[str, Any] | None]  # run dirs (policy.pt or eval/step_*) -> training config
    videos: list[Path]
    roots: list[Path]


def _num(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def _bad(path: Path, why: str) -> ReportError:
    return ReportError(f"{path}: not eval JSON of the auv-eval schema (docs/ARCHITECTURE.md): {why}")


def _check_example(path: Path, ex: Any, n_agents: int) -> dict[str, Any]:
    def points(v: Any) -> bool:
        return (
            isinstance(v, list)
            and len(v) >= 1
            and all(isinstance(p, list) and len(p) == 3 and all(_num(c) for c in p) for p in v)
        )

    if not isinstance(ex, dict) or not (ex.get("route") is None or points(ex.get("route"))):
        raise _bad(path, "episode_example.route must be null or a list of [x, y, z] points")
    agents = ex.get("agents")
    if not isinstance(agents, list) or len(agents) != n_agents or not all(points(a) for a in agents):
        raise _bad(path, f"episode_example.agents must hold {n_agents} lists of [x, y, z] points")
    return ex


def _check_end_reasons(path: Path, ends: Any, successes: list[int], episodes: int) -> list[dict[str, int]]:
    if not isinstance(ends, list) or len(ends) != len(successes):
        raise _bad(path, f"end_reasons must hold one object per agent ({len(successes)})")
    out = []
    for i, row in enumerate(ends):
        ok = isinstance(row, dict) and all(
            isinstance(row.get(k), int) and not isinstance(row.get(k), bool) and row[k] >= 0
            for k in END_REASONS
        )
        if not ok:
            raise _bad(path, f"end_reasons[{i}] must count {', '.join(END_REASONS)} as integers >= 0")
        if sum(row[k] for k in END_REASONS) > episodes or row["success"] != successes[i]:
            raise _bad(path, f"end_reasons[{i}] {row} disagrees with {successes[i]} successes of {episodes}")
        out.append({k: row[k] for k in END_REASONS})
    return out


def parse_eval(path: Path, data: Any, curve_point: bool = False) -> EvalResult:
    """Validate one eval JSON object; raise ReportError naming the file and the field at fault.

    curve_point: a training-time eval/step_<frames>.json, whose intensity may be the [lo, hi] range (or
    null) of a domain-randomised run."""
    if not isinstance(data, dict):
        raise _bad(path, f"top level is {type(data).__name__}, expected an object")
    for key in TOP_KEYS:
        if key not in data:
            raise _bad(path, f"missing field {key!r}")
    policy, intensity, episodes = data["policy"], data["intensity"], data["episodes"]
    if not isinstance(policy, str) or not policy:
        raise _bad(path, "policy must be a non-empty string")
    label = data.get("label")
    if label is not None and (not isinstance(label, str) or not label):
        raise _bad(path, f"label must be a non-empty string or null, got {label!r}")
    rng = None
    if intensity is None and curve_point:  # the training-time evaluator of a domain-randomised run
        rng, intensity = [], 0.0
    if isinstance(intensity, list) and len(intensity) == 2 and all(_num(x) for x in intensity):
        if not curve_point:  # a domain-randomised evaluation: no Table 1 column to put it in
            raise ReportError(
                f"{path}: intensity is a range {intensity} (domain-randomised evaluation); Table 1 needs one "
                "evaluation per fixed intensity (evaluate a robust policy at each)"
            )
        rng, intensity = [float(x) for x in intensity], float(sum(intensity) / 2)
    if not _num(intensity) or intensity < 0:
        raise _bad(path, f"intensity must be a number >= 0 (m/s), got {intensity!r}")
    if not isinstance(episodes, int) or isinstance(episodes, bool) or episodes < 1:
        raise _bad(path, f"episodes must be a positive integer, got {episodes!r}")
    secs = data.get("train_seconds")
    if secs is not None and (not _num(secs) or secs < 0):
        raise _bad(path, f"train_seconds must be a number >= 0 (s), got {secs!r}")
    per_agent = data["per_agent"]
    if not isinstance(per_agent, list) or not per_agent:
        raise _bad(path, "per_agent must be a non-empty list")
    successes = []
    for i, agent in enumerate(per_agent):
        if not isinstance(agent, dict) or "success_rate" not in agent or "ci95" not in agent:
            raise _bad(path, f"per_agent[{i}] must be an object with success_rate and ci95")
        rate, ci = agent["success_rate"], agent["ci95"]
        if not _num(rate) or not 0.0 <= rate <= 1.0:
            raise _bad(path, f"per_agent[{i}].success_rate must be a fraction in [0, 1], got {rate!r}")
        if not (isinstance(ci, list) and len(ci) == 2 and all(_num(c) for c in ci)):
            raise _bad(path, f"per_agent[{i}].ci95 must be [low, high]")
        k = rate * episodes
        if abs(k - round(k)) > 1e-6 * max(1, episodes):
            raise _bad(path, f"per_agent[{i}].success_rate {rate} x {episodes} episodes is not a whole count")
        successes.append(int(round(k)))
    mean = data["mean_success_rate"]
    # auv-eval rounds the mean to 4 decimals
    if not _num(mean) or abs(mean - sum(successes) / (episodes * len(successes))) > 1e-4:
        raise _bad(path, f"mean_success_rate {mean!r} is not the mean of per_agent success_rate")
    seed = data.get("seed")
    if seed is not None and (not isinstance(seed, int) or isinstance(seed, bool)):
        raise _bad(path, f"seed must be an integer, got {seed!r}")
    frames = data.get("frames")
    if frames is not None and (not isinstance(frames, int) or isinstance(frames, bool)):
        raise _bad(path, f"frames must be an integer, got {frames!r}")
    example = data.get("episode_example")
    if example is not None:
        example = _check_example(path, example, len(successes))
    ends = data.get("end_reasons")
    if ends is not None:
        ends = _check_end_reasons(path, ends, successes, episodes)
    return EvalResult(
        path=path,
        policy=policy,
        label=label or policy,
        intensity=float(intensity),
        episodes=episodes,
        seed=seed,
        successes=successes,
        mean_success_rate=float(mean),
        frames=frames,
        episode_example=example,
        intensity_range=rng,
        end_reasons=ends,
        raw=data,
    )


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError(f"{path}: cannot be read: {e}") from None
    except json.JSONDecodeError as e:
        raise ReportError(f"{path}: not valid JSON ({e})") from None


def load_train_config(run_dir: Path) -> dict[str, Any] | None:
    """The run's training config, or None when it has none: its config.yaml (what auv-train wrote at its last
    start: a resume with overrides, e.g. a new intensity, changes it) else .hydra/config.yaml (the launch)."""
    cfg = next(
        (c for c in (run_dir / "config.yaml", run_dir / ".hydra" / "config.yaml") if c.is_file()), None
    )
    if cfg is None:
        return None
    try:
        data = yaml.safe_load(cfg.read_text())
    except (OSError, yaml.YAMLError) as e:
        raise ReportError(f"{cfg}: unreadable Hydra config: {e}") from None
    # an auv-eval job has no collector group: only training configs count
    return data if isinstance(data, dict) and "collector" in data else None


def _train_dir_of(path: Path, root: Path) -> tuple[Path | None, dict[str, Any] | None]:
    """Walk up from the eval file to `root` and return the nearest training run dir and its config."""
    d = path.parent
    root = root if root.is_dir() else root.parent
    while True:
        cfg = load_train_config(d)
        if cfg is not None or (d / "policy.pt").is_file():
            return d, cfg
        if d == root or d.parent == d or root not in d.parents:
            return None, None
        d = d.parent


def _checkpoint_run(data: dict[str, Any]) -> tuple[Path, dict[str, Any]] | None:
    """auv-eval policy=checkpoint keeps its config: the checkpoint's run dir holds the training config."""
    ckpt = ((data.get("config") or {}) if isinstance(data.get("config"), dict) else {}).get("checkpoint")
    if not isinstance(ckpt, str) or not ckpt:
        return None
    p = Path(ckpt)
    for d in (p, p.parent, p.parent.parent):
        if d.is_dir() and (cfg := load_train_config(d)) is not None:
            return d, cfg
    return None


def label_of(policy: str, train_cfg: dict[str, Any] | None, label: str | None = None) -> str:
    """Row-group label: the evaluation's own `label` (auv-eval label=...) if it has one; baselines keep their
    name; a trained policy is "sac-robust" (domain-randomised), "sac-curriculum" (warm-started, init_from)
    or "sac"."""
    if label:
        return label
    if policy in BASELINES:
        return policy
    if policy == "checkpoint" or train_cfg is not None:
        cfg = train_cfg or {}
        if (cfg.get("current") or {}).get("intensity_range"):
            return "sac-robust"
        return "sac-curriculum" if cfg.get("init_from") else "sac"
    return policy


def _walk(root: Path, exclude: list[Path]):
    for dirpath, dirnames, filenames in os.walk(root):
        d = Path(dirpath)
        dirnames[:] = sorted(
            n
            for n in dirnames
            if not n.startswith(".") and n not in SKIP_DIRS and (d / n).resolve() not in exclude
        )
        for name in sorted(filenames):
            yield d / name


def collect(paths: list[str | Path], exclude: list[Path] = ()) -> Inputs:
    """Read every eval result under `paths`; raise ReportError when there is none or one is malformed."""
    exclude = [Path(p).resolve() for p in exclude]
    results: list[EvalResult] = []
    curves: dict[Path, list[EvalResult]] = {}
    runs: dict[Path, dict[str, Any] | None] = {}
    videos: list[Path] = []
    roots: list[Path] = []
    seen: set[Path] = set()
    for arg in paths:
        root = Path(arg)
        if not root.exists():
            raise ReportError(f"{root}: no such file or directory")
        roots.append(root)
        if root.is_file():
            if root.suffix != ".json":
                raise ReportError(f"{root}: expected an eval .json file or a directory")
            files, n_json = [root], 1
        else:
            files = list(_walk(root, exclude))
            n_json = sum(f.suffix == ".json" for f in files)
        found = 0
        for f in files:
            rp = f.resolve()
            if rp in seen:
                continue
            seen.add(rp)
            if f.name == "policy.pt":
                runs.setdefault(f.parent, load_train_config(f.parent))
                continue
            if f.suffix in (".gif", ".mp4") and f.with_suffix(".json").is_file():
                videos.append(f)  # auv-eval eval.video=true: episode 0 through the AUV cameras
                continue
            if f.suffix != ".json":
                continue
            data = _read_json(f)
            if f is not root and not (isinstance(data, dict) and any(k in data for k in EVAL_KEYS)):
                continue  # some other JSON (metadata, logger output): not ours to judge
            step = STEP_RE.match(f.name) if f.parent.name == "eval" else None
            res = parse_eval(f, data, curve_point=step is not None)
            if step:
                run = f.parent.parent
                res.frames = int(step.group(1))
                res.train_seconds = data.get("train_seconds")
                res.run_dir, res.train_cfg = run, load_train_config(run)
                res.label = label_of(res.policy, res.train_cfg, data.get("label"))
                runs.setdefault(run, res.train_cfg)
                curves.setdefault(run, []).append(res)
            else:
                res.run_dir, res.train_cfg = _train_dir_of(f, root)
                if res.train_cfg is None:
                    res.run_dir, res.train_cfg = _checkpoint_run(data) or (res.run_dir, None)
                res.label = label_of(res.policy, res.train_cfg, data.get("label"))
                results.append(res)
            found += 1
        if found == 0:
            raise ReportError(
                f"{root}: no eval results (looked for JSON with {' and '.join(EVAL_KEYS)} "
                f"in {n_json} .json file(s); run the sweep or auv-eval first)"
            )
    for pts in curves.values():
        pts.sort(key=lambda r: r.frames)
    return Inputs(results=results, curves=curves, runs=runs, videos=videos, roots=roots)
