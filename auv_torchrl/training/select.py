"""Each AUV's policy chosen on validation episodes: AUV i acts as the candidate whose AUV i did best there.

    python -m auv_torchrl.training.select OUT_DIR VALIDATION_JSON...
    python -m auv_torchrl.training.select --best VALIDATION_JSON...    # the best whole candidate's dir
    python -m auv_torchrl.training.select --summary OUT_DIR/chosen.json  # every candidate's validation

Each VALIDATION_JSON is the auv-eval result (policy=checkpoint) of one candidate policy, all on the same
episodes (intensity, episode count, seed, seed_offset) of the same env and current settings. Each AUV has its own actor, so a
policy can take AUV i's actor from one candidate and AUV j's from another. Rule, for AUV i: the highest
success rate of AUV i; a tie goes to the higher mean success rate, then to the later argument.
OUT_DIR gets policy.pt (auv_torchrl.agents.policy_io.compose_policy), the config.yaml of AUV 1's
candidate (what the launchers' job_config reads), and chosen.json (the rule's inputs and choice), all
written in a hidden sibling dir and renamed into place: OUT_DIR is never half-written.
Validation episodes must be disjoint from the ones the result is then reported on (the recipes use
recipe.val_seed_offset=2000000; Table 1's are 1000000..).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

from auv_torchrl.agents.policy_io import compose_policy
from auv_torchrl.errors import CheckpointError

SAME = ("intensity", "episodes", "seed")  # top-level keys every candidate's result must share


def read_candidate(path: Path) -> dict:
    try:
        res = json.loads(path.read_text())
        cfg = res["config"]
        return {
            "json": str(path),
            "files": [str(path)],
            "policy": Path(cfg["checkpoint"]),
            "per_agent": [a["success_rate"] for a in res["per_agent"]],
            "mean": res["mean_success_rate"],
            "same": {
                **{k: res[k] for k in SAME},
                "seed_offset": cfg["eval"]["seed_offset"],
                "env": cfg["env"],
                "current": cfg["current"],
            },
            "kind": cfg["policy"],
        }
    except FileNotFoundError:
        raise CheckpointError(f"select: {path} does not exist") from None
    except (ValueError, KeyError, TypeError) as exc:
        raise CheckpointError(
            f"select: {path} is not an auv-eval result ({type(exc).__name__}: {exc})"
        ) from None


def choose(cands: list[dict]) -> list[int]:
    """Index of the candidate chosen for each AUV (the rule in the module doc)."""
    n = len(cands[0]["per_agent"])
    order = range(len(cands))
    return [max(order, key=lambda c: (cands[c]["per_agent"][i], cands[c]["mean"], c)) for i in range(n)]


def read_candidates(results: list) -> list[dict]:
    """Every result read and checked: trained checkpoints, evaluated on the same episodes. Results of one
    policy at several intensities make one candidate, scored by its means over them."""
    if not results:
        raise CheckpointError("select: no validation results given")
    groups: dict[Path, list[dict]] = {}
    for p in results:
        c = read_candidate(Path(p))
        if c["kind"] != "checkpoint":
            raise CheckpointError(
                f"select: {c['json']} evaluated policy={c['kind']}, not a trained checkpoint"
            )
        groups.setdefault(c["policy"], []).append(c)
    cands = [_combined(sorted(g, key=lambda c: c["same"]["intensity"])) for g in groups.values()]
    first = cands[0]
    for c in cands:
        if [r["intensity"] for r in c["same"]] != [r["intensity"] for r in first["same"]]:
            raise CheckpointError(
                f"select: {c['json']} and {first['json']} were not evaluated at the same intensities"
            )
        for mine, theirs in zip(c["same"], first["same"], strict=True):
            for key, val in mine.items():
                if val != theirs[key]:
                    raise CheckpointError(
                        f"select: {c['json']} and {first['json']} were not evaluated on the same episodes "
                        f"({key}: {val!r} vs {theirs[key]!r})"
                    )
        if len(c["per_agent"]) != len(first["per_agent"]):
            raise CheckpointError(f"select: {c['json']} has another number of AUVs than {first['json']}")
    return cands


def _combined(results: list[dict]) -> dict:
    """One candidate from its results at distinct intensities: per-AUV and mean success averaged over them."""
    inten = [r["same"]["intensity"] for r in results]
    if len(set(inten)) != len(inten):
        raise CheckpointError(f"select: {results[0]['policy']} has two results at one intensity ({inten})")
    n = len(results)
    per_agent = [sum(r["per_agent"][i] for r in results) / n for i in range(len(results[0]["per_agent"]))]
    return {
        **results[0],
        "json": ", ".join(r["json"] for r in results),
        "files": [f for r in results for f in r["files"]],
        "per_agent": per_agent,
        "mean": sum(r["mean"] for r in results) / n,
        "same": [r["same"] for r in results],
    }


def best_whole(results: list) -> Path:
    """launch SELECT=1: the dir of the candidate with the highest mean success (a tie: the later one)."""
    cands = read_candidates(results)
    return _run_dir(cands[max(range(len(cands)), key=lambda c: (cands[c]["mean"], c))]["policy"])


def select_agents(out_dir: str | Path, results: list) -> dict:
    cands = read_candidates(results)
    picks = choose(cands)
    first_cfg = _run_dir(cands[picks[0]]["policy"]) / "config.yaml"
    if not first_cfg.is_file():
        raise CheckpointError(f"select: no training config at {first_cfg}")
    chosen = {
        "rule": "per AUV: highest validation success rate; ties: higher mean, then the later candidate",
        **_episodes(cands[0]),
        "agents": [
            {"policy": str(cands[c]["policy"]), "validation": _files(cands[c]),
             "success_rate": cands[c]["per_agent"][i], "mean_success_rate": cands[c]["mean"]}
            for i, c in enumerate(picks)
        ],
        "candidates": [_files(c) for c in cands],
    }  # fmt: skip
    out = Path(out_dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))  # all three files, then one rename
    try:
        compose_policy(
            tmp / "policy.pt", [cands[c]["policy"] for c in picks], meta={"selected": chosen["agents"]}
        )
        shutil.copyfile(first_cfg, tmp / "config.yaml")
        (tmp / "chosen.json").write_text(json.dumps(chosen, indent=2) + "\n")
        if out.exists():  # a rerun: the old choice goes only once the new one is complete
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old.", dir=out.parent))
            os.replace(out, old / out.name)
            os.replace(tmp, out)
            shutil.rmtree(old)
        else:
            os.replace(tmp, out)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    return chosen


def _episodes(cand: dict) -> dict:
    """The validation episodes' keys: one value, or a list over the intensities of a combined candidate."""
    rows = cand["same"]
    return {k: rows[0][k] if len(rows) == 1 else [r[k] for r in rows] for k in (*SAME, "seed_offset")}


def _files(cand: dict) -> str | list[str]:
    """A candidate's validation results: one path, or a list over the intensities of a combined candidate."""
    return cand["files"][0] if len(cand["files"]) == 1 else cand["files"]


def summary(chosen_json: str | Path) -> dict:
    """The rule, the choice and each candidate's validation success per intensity, read from chosen.json and
    the validation results it names. A candidate is "job <checkpoint>" when it lies in the selecting job's
    dir (chosen.json's grandparent), else "stage <checkpoint>"."""
    path = Path(chosen_json)
    try:
        chosen = json.loads(path.read_text())
        files = chosen["candidates"]
        picked = [a["policy"] for a in chosen["agents"]]
    except FileNotFoundError:
        raise CheckpointError(f"select: {path} does not exist") from None
    except (ValueError, KeyError, TypeError) as exc:
        raise CheckpointError(f"select: {path} is not a chosen.json ({type(exc).__name__}: {exc})") from None
    job = path.resolve().parent.parent
    names, rows = {}, {}
    for group in files:
        group = [group] if isinstance(group, str) else group
        per = [read_candidate(Path(f)) for f in group]
        policy = per[0]["policy"]
        name = f"{'job' if job in policy.resolve().parents else 'stage'} {_run_dir(policy).name}"
        names[str(policy)] = name
        rows[name] = {
            str(c["same"]["intensity"]): {"mean": round(c["mean"], 4), "per_agent": c["per_agent"],
                                          "episodes": c["same"]["episodes"]}
            for c in sorted(per, key=lambda c: c["same"]["intensity"])
        }  # fmt: skip
    return {
        "rule": chosen["rule"] + " (success averaged over the validation intensities)",
        "chosen per AUV": [names.get(p, p) for p in picked],
        "validation episodes": {k: chosen[k] for k in (*SAME, "seed_offset") if k in chosen},
        "candidates": rows,
    }


def _run_dir(policy: Path) -> Path:
    return policy if policy.is_dir() else policy.parent


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m auv_torchrl.training.select", description=__doc__.split("\n")[0]
    )
    mode = p.add_mutually_exclusive_group()
    mode.add_argument(
        "--best",
        action="store_true",
        help="no OUT_DIR: print the dir of the candidate best on mean success (launch SELECT=1)",
    )
    mode.add_argument(
        "--summary",
        action="store_true",
        help="no OUT_DIR: print the JSON summary of a chosen.json (each candidate's validation success)",
    )
    p.add_argument("out_dir", nargs="?", help="where policy.pt, config.yaml and chosen.json go")
    p.add_argument("results", nargs="+", help="auv-eval JSON of each candidate on the validation episodes")
    args = p.parse_args(argv)
    if not (args.best or args.summary) and args.out_dir is None:
        p.error("give OUT_DIR and at least one VALIDATION_JSON (or --best, or --summary CHOSEN_JSON)")
    try:
        if args.summary:
            if args.out_dir is not None or len(args.results) != 1:
                p.error("--summary takes one CHOSEN_JSON")
            print(json.dumps(summary(args.results[0]), indent=1))
            return 0
        if args.best:
            print(best_whole([args.out_dir, *args.results] if args.out_dir else args.results))
            return 0
        chosen = select_agents(args.out_dir, args.results)
    except CheckpointError as exc:
        print(exc, file=sys.stderr)
        return 2
    for i, a in enumerate(chosen["agents"]):
        print(f"AUV{i + 1}: {a['policy']} (validation {a['success_rate']:.2%})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
