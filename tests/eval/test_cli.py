"""auv-eval as a user runs it: a subprocess, real env, real JSON; bad settings exit 2 with one message."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from auv_torchrl.config import compose
from auv_torchrl.errors import CheckpointError, ConfigError
from auv_torchrl.evaluate import CHECKPOINT_ARG_KEY, _precheck, _rewrite_checkpoint_arg, run
from auv_torchrl.evaluation import check_result

REPO = Path(__file__).resolve().parents[2]
TINY = ["env.camera.size=16", "env.max_steps=40", "env.pipeline.length=30", "current.intensity=0.25"]


AUV_EVAL = Path(sys.executable).parent / "auv-eval"  # the console script of the editable install


def _auv_eval(args, cwd, script=False, env=None):
    env = {**os.environ, "MUJOCO_GL": "egl", "PYOPENGL_PLATFORM": "egl", **(env or {})}
    cmd = [str(AUV_EVAL)] if script else [sys.executable, "-m", "auv_torchrl.evaluate"]
    return subprocess.run([*cmd, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize(
    "args,needle",
    [
        (["eval.episodes=0"], "eval.episodes"),
        (["policy=checkpoint", "checkpoint=does/not/exist.pt"], "does/not/exist.pt"),
        (["eval.episodez=3"], "episodez"),
    ],
)
def test_bad_settings_exit_2_with_one_message_and_no_file(tmp_path, args, needle):
    out = tmp_path / "eval.json"
    proc = _auv_eval([*args, f"eval.output={out}"], tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert needle in proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout
    assert not out.exists()
    assert not list(tmp_path.rglob("*.json"))


@pytest.mark.parametrize(
    "args,error,needle",
    [
        (["policy=foo"], ConfigError, "unknown policy 'foo'"),
        (["policy=checkpoint"], ConfigError, "checkpoint=PATH"),
        (["current.intensity=-0.5"], ConfigError, "intensity"),  # the env's own check, before any episode
        (["env.n_agents=0"], ConfigError, "n_agents"),
        (["eval.torch_threads=0"], ConfigError, "eval.torch_threads must be >= 1"),
        (["eval.intensity=0.5"], ConfigError, "auv-eval plays current.intensity"),
    ],
)
def test_bad_settings_are_named_before_simulating(tmp_path, args, error, needle):
    out = tmp_path / "eval.json"
    cfg = compose([*args, f"eval.output={out}"], config_name="evaluate")
    with pytest.raises(error, match=needle):
        run(cfg, str(tmp_path))
    assert not list(tmp_path.rglob("*.json"))


def test_wrong_type_is_one_message_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        _precheck(["eval.episodes=many"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("auv-eval: error:") and "eval.episodes" in err and "Traceback" not in err


def test_auv_eval_end_to_end_writes_contract_json(tmp_path):
    out = tmp_path / "res" / "los.json"
    proc = _auv_eval(
        [
            "policy=los",
            "eval.episodes=2",
            "seed=3",
            f"eval.output={out}",
            f"hydra.run.dir={tmp_path / 'run'}",
            *TINY,
        ],
        tmp_path,
        script=True,
        env={"TQDM_DISABLE": "0"},  # the progress bar even though stderr is no terminal here
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "auv-eval: 100%" in proc.stderr and "2/2" in proc.stderr and "auv-eval: " not in proc.stdout
    result = json.loads(out.read_text())
    check_result(result)
    assert result["policy"] == "los" and result["episodes"] == 2 and result["intensity"] == 0.25
    assert result["label"] is None  # label=...: auv-report's row group (tests/report)
    assert result["seed"] == 3 and result["config"]["env"]["camera"]["size"] == 16
    n = len(result["per_agent"])
    assert n == result["config"]["env"]["n_agents"]
    for agent, ends in zip(result["per_agent"], result["end_reasons"], strict=True):
        assert 0 < agent["mean_steps"] <= 40
        assert sum(ends[k] for k in ("success", "collision", "lost", "timeout")) == 2 and ends["running"] == 0
        assert (
            ends["success"] == round(2 * agent["success_rate"]) and ends["collision"] == agent["collisions"]
        )
    ex = result["episode_example"]
    assert len(ex["agents"]) == n and len(ex["route"]) >= 2
    assert all(len(p) == 3 for p in ex["route"]) and all(len(p) == 3 for p in ex["agents"][0])
    assert json.loads((tmp_path / "run" / "eval.json").read_text()) == result
    assert "success" in proc.stdout and "mean_success" in proc.stdout and "t-out" in proc.stdout


def _saved_policy(path, image_size=16):
    from auv_torchrl.agents.policy_io import save_policy
    from auv_torchrl.agents.sac import NetSpec, make_actor

    spec = NetSpec(image_size=image_size)
    return save_policy(path, make_actor(spec.make()), spec)


def test_checkpoint_policy_in_process(tmp_path):
    ckpt = _saved_policy(tmp_path / "run" / "policy.pt")
    cfg = compose(
        ["policy=checkpoint", "eval.episodes=1", "label=sac-x", f"eval.output={tmp_path / 'c.json'}", *TINY],
        config_name="evaluate",
    )
    cfg.checkpoint = str(ckpt)
    result = run(cfg)
    check_result(result)
    assert result["policy"] == "checkpoint" and result["config"]["checkpoint"] == str(ckpt)
    assert result["label"] == "sac-x" and json.loads((tmp_path / "c.json").read_text())["label"] == "sac-x"
    (tmp_path / "bad.pt").write_bytes(b"not a policy")
    cfg.checkpoint = str(tmp_path / "bad.pt")
    with pytest.raises(CheckpointError, match="bad.pt"):
        run(cfg)


@pytest.mark.slow
def test_checkpoint_path_on_the_command_line(tmp_path):
    """`checkpoint=PATH` although conf/checkpoint/ is also a config group (training's)."""
    ckpt = _saved_policy(tmp_path / "run" / "policy.pt")
    out = tmp_path / "ck.json"
    proc = _auv_eval(
        [
            "policy=checkpoint",
            f"checkpoint={ckpt}",
            "eval.episodes=1",
            f"eval.output={out}",
            f"hydra.run.dir={tmp_path / 'h'}",
            *TINY,
        ],
        tmp_path,
        script=True,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert json.loads(out.read_text())["config"]["checkpoint"] == str(ckpt)


def test_checkpoint_env_shape_comes_from_the_checkpoint(tmp_path):
    """A 16 px policy evaluates with the 64 px evaluation default unless the camera size is given."""
    ckpt = _saved_policy(tmp_path / "run" / "policy.pt", image_size=16)
    rest = [t for t in TINY if not t.startswith("env.camera.size")]
    cfg = compose(["policy=checkpoint", "eval.episodes=1", *rest], config_name="evaluate")
    cfg.checkpoint = str(ckpt)
    assert cfg.env.camera.size == 64
    result = run(cfg, explicit=rest)
    assert result["config"]["env"]["camera"]["size"] == 16
    cfg = compose(
        ["policy=checkpoint", "eval.episodes=1", "env.camera.size=32", *rest], config_name="evaluate"
    )
    cfg.checkpoint = str(ckpt)
    with pytest.raises(CheckpointError, match="camera.size=16"):  # an explicit size is kept, and named
        run(cfg, explicit=["env.camera.size=32", *rest])


@pytest.mark.parametrize(
    "path", ["runs/a/policy.pt", "/tmp/with space/policy.pt", "runs/x=[1]/p.pt", "it's/p.pt"]
)
def test_checkpoint_arg_reaches_hydra_as_the_same_path(path):
    """`checkpoint=PATH` becomes `+_checkpoint=PATH`; a path Hydra's grammar rejects is quoted, not mangled."""
    args = _rewrite_checkpoint_arg(["policy=checkpoint", "checkpoint=old.pt", f"checkpoint={path}"])
    assert args[0] == "policy=checkpoint" and len(args) == 2  # the last checkpoint= wins
    cfg = compose(args, config_name="evaluate")
    assert cfg[CHECKPOINT_ARG_KEY] == path


@pytest.mark.slow
def test_multirun_sweeps_checkpoints(tmp_path):
    """`auv-eval -m checkpoint=a,b`: one evaluation per checkpoint, each JSON naming its own."""
    ckpts = [str(_saved_policy(tmp_path / name / "policy.pt")) for name in ("a", "b")]
    proc = _auv_eval(
        [
            "-m",
            "policy=checkpoint",
            f"checkpoint={','.join(ckpts)}",
            "eval.episodes=1",
            f"hydra.sweep.dir={tmp_path / 'sweep'}",
            *TINY,
        ],
        tmp_path,
        script=True,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    outs = sorted((tmp_path / "sweep").glob("*/eval.json"))
    assert [json.loads(p.read_text())["config"]["checkpoint"] for p in outs] == ckpts
    assert all(CHECKPOINT_ARG_KEY not in json.loads(p.read_text())["config"] for p in outs)


def test_auv_eval_builds_the_env_of_any_composed_current():
    """auv-eval builds its env from the composed config itself: a sum of currents (lists of dicts) included."""
    from auv_torchrl.config import compose
    from auv_torchrl.evaluate import build_env

    cfg = compose(
        [
            "current.kind=sum",
            "current.components=[{kind:uniform,intensity:0.3},{kind:tidal,intensity:0.1}]",
            "env.camera.size=8",
        ],
        config_name="evaluate",
    )
    env = build_env(cfg)
    try:
        assert env.field.kind == "sum" and len(env.field.components) == 2
        assert env.reset()[("agents", "observation", "pixels")].shape[-1] == 8
    finally:
        env.close()


def test_pretrained_policy_plays_from_the_package(tmp_path):
    """policy=pretrained is the packaged policy.pt: its camera size adopted, its label 'pretrained', the same
    actions as policy=checkpoint on that file; SOURCE.json names the config that trained it."""
    from omegaconf import OmegaConf

    from auv_torchrl.agents.policy_io import read_policy_file
    from auv_torchrl.agents.pretrained import PRETRAINED_DIR, pretrained_policy, pretrained_source

    args = ["eval.episodes=2", "current.intensity=1.0", "env.max_steps=60"]
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        cfg = compose(["policy=pretrained", *args], config_name="evaluate")
        pre = run(cfg, explicit=args)
        assert torch.get_num_threads() == 2  # eval.torch_threads (1) held only while playing
        assert cfg.checkpoint is None and cfg.policy == "pretrained"  # the caller's config is left as it was
        bad = compose(["policy=pretrained", "current.intensity=-0.5"], config_name="evaluate")
        with pytest.raises(ConfigError, match="intensity"):
            run(bad)  # the env refuses it
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(threads)
    check_result(pre)
    assert pre["policy"] == "pretrained" and pre["label"] == "pretrained"
    assert pre["config"]["checkpoint"] == str(pretrained_policy())
    payload = read_policy_file(pretrained_policy())
    assert pre["config"]["env"]["camera"]["size"] == payload["spec"]["image_size"]
    same = compose(["policy=checkpoint", *args], config_name="evaluate")
    same.checkpoint = str(pretrained_policy())
    assert run(same, explicit=args)["per_agent"] == pre["per_agent"]
    source, trained = pretrained_source(), OmegaConf.load(PRETRAINED_DIR / "config.yaml")
    assert source["frames"] == payload["meta"].get("frames") and len(source["commit"]) == 40
    if "selected" in payload["meta"]:  # a composed policy: each AUV's actor names its checkpoint
        assert len(source["actors"]) == payload["spec"]["n_agents"] and all(source["actors"])
    assert OmegaConf.to_container(trained) == source["config"]


def test_pretrained_with_a_checkpoint_is_refused():
    cfg = compose(["policy=pretrained"], config_name="evaluate")
    cfg.checkpoint = "x.pt"
    with pytest.raises(ConfigError, match="policy=pretrained is the packaged policy"):
        run(cfg)
