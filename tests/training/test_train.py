"""auv-train end to end on the real env and real worker processes (tiny configs)."""

import json
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest
import torch
from omegaconf import OmegaConf
from training_helpers import PY, REPO, TINY, compose_tiny, run_train

from auv_torchrl.errors import CheckpointError, ConfigError


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("tiny") / "run"
    proc = run_train([*TINY, "eval.video=true"], run_dir)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return run_dir, proc


def test_tiny_run_leaves_policy_metrics_eval_and_checkpoints(tiny_run):
    from auv_torchrl.evaluation import check_result

    run_dir, proc = tiny_run
    assert (run_dir / "config.yaml").is_file() and (run_dir / "policy.pt").is_file()
    assert sorted(p.name for p in (run_dir / "eval").glob("step_*.json")) == [
        "step_200.json",
        "step_400.json",
    ]
    res = json.loads((run_dir / "eval" / "step_400.json").read_text())
    check_result(res)
    assert res["frames"] == 400 and res["episodes"] == 2 and len(res["per_agent"]) == 3
    first = json.loads((run_dir / "eval" / "step_200.json").read_text())
    assert 0 < first["train_seconds"] < res["train_seconds"]  # the run's wall time at each round's weights
    ckpts = sorted(p.name for p in (run_dir / "checkpoints").iterdir())
    assert ckpts == ["checkpoint-000000000200", "checkpoint-000000000400"]
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["frames"] == 400 and summary["updates"] > 0
    assert list((run_dir / "logs").rglob("*.csv")), "csv logger wrote nothing"
    assert "final success" in proc.stdout
    # where the loop's time went, per phase: the collector's wait and the updates are never free
    sec = json.loads((run_dir / "progress.json").read_text())["seconds"]
    assert set(sec) == {"collect", "replay", "update", "weights", "eval", "checkpoint", "other"}
    assert sec["collect"] > 0 and sec["update"] > 0 and min(sec.values()) >= 0
    assert list((run_dir / "logs").rglob("seconds/update.csv")), "phase times not logged"


def test_tiny_run_resolves_device_auto_to_cpu_and_records_it(tiny_run):
    """device=auto (the default) is cpu on a machine without CUDA: printed, and recorded with the run."""
    from auv_torchrl.agents.policy_io import read_policy_file

    run_dir, proc = tiny_run
    assert "auv-train: device cpu (auto: no CUDA available), collector policy cpu" in proc.stdout.splitlines()
    assert OmegaConf.load(run_dir / "config.yaml").device == "auto"
    for name in ("progress.json", "summary.json"):
        assert json.loads((run_dir / name).read_text())["device"] == "cpu", name
    payload = read_policy_file(run_dir)
    assert payload["meta"]["device"] == "cpu"
    assert {v.device.type for v in payload["state_dict"].values()} == {"cpu"}


def test_async_collector_trains(tmp_path):
    """collector.sync=false: two MultiAsyncCollector workers, their batches in the compact replay, updates."""
    run_dir = tmp_path / "run"
    proc = run_train([*TINY, "collector.sync=false", "eval.every_frames=0"], run_dir)
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["frames"] == 400 and summary["updates"] == 2 * 4  # 2 per batch of 100 from frame 100 on
    progress = json.loads((run_dir / "progress.json").read_text())
    assert len(progress["collector_pids"]) == 2 and progress["seconds"]["update"] > 0


def test_start_stage_collects_at_its_intensity_then_the_runs(tmp_path):
    """collector.start_intensity / start_frames: the first 200 frames at 0.2 m/s, then new workers at 0.8 m/s;
    the replay holds both, in order, and the training-time evaluation runs at the run's own 0.8 m/s."""
    from tensordict import TensorDict

    run_dir = tmp_path / "run"
    args = ["current=uniform", "current.intensity=0.8", "collector.start_intensity=0.2"]
    proc = run_train([*TINY, *args, "collector.start_frames=200"], run_dir)
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["frames"] == 400 and summary["updates"] == 2 * 4  # 2 per batch of 100 from frame 100 on
    stored = TensorDict.load_memmap(run_dir / "replay")  # in collection order; invalid slots: segment tails
    speed = stored["agents", "observation", "current"][stored["valid"].reshape(-1)][..., :2].norm(dim=-1)
    assert speed.shape == (400, 3)
    assert torch.allclose(speed[:200], torch.tensor(0.2)) and torch.allclose(speed[200:], torch.tensor(0.8))
    assert json.loads((run_dir / "eval" / "step_200.json").read_text())["intensity"] == 0.8


def test_eval_intensity_sets_the_training_evaluators_current():
    """eval.intensity: the evaluator's env blows at that speed and its JSON says so; null: the run's own."""
    from auv_torchrl.envs import EnvFactory
    from auv_torchrl.training.builders import eval_current

    def speed(container):
        env = EnvFactory(container, threads=1)()
        try:
            return env.reset()["agents", "observation", "current"][..., :2].norm(dim=-1)
        finally:
            env.close()

    for given, want in ((0.3, 0.3), (None, 0.8)):
        given_arg = "null" if given is None else given
        cfg = compose_tiny(["current=uniform", "current.intensity=0.8", f"eval.intensity={given_arg}"])
        container, record = eval_current(cfg, OmegaConf.to_container(cfg, resolve=True))
        assert record == {"intensity": want}
        assert torch.allclose(speed(container), torch.tensor(want)), given
    cfg = compose_tiny(["current.intensity_range=[0.25,1.2]"])
    assert eval_current(cfg, OmegaConf.to_container(cfg, resolve=True))[1] == {
        "intensity": None, "intensity_range": [0.25, 1.2]
    }  # fmt: skip


def test_start_stage_is_chosen_by_the_frames_done():
    """A run (or a resume) below collector.start_frames collects at start_intensity up to start_frames; from
    there on, at its own current (intensity_range included)."""
    from auv_torchrl.training.builders import collector_stage

    cfg = compose_tiny(
        ["current.intensity_range=[0.5,1.0]", "collector.start_intensity=0.2", "collector.flip_current_v=0"]
    )
    cfg.collector.start_frames = 200
    own = OmegaConf.to_container(cfg, resolve=True)
    for done in (0, 100):
        stage, until = collector_stage(cfg, own, done)
        assert until == 200 and stage["current"]["intensity"] == 0.2
        assert stage["current"]["intensity_range"] is None and stage["env"] == own["env"]
    assert own["current"]["intensity_range"] == [0.5, 1.0]  # the run's own config is not changed
    for done in (200, 300):
        assert collector_stage(cfg, own, done) == (own, 400)


def test_flip_current_v_reaches_the_workers_only():
    """collector.flip_current_v (default 0.5) sets the workers' current.flip_v_prob, in the start stage too;
    the run's own config (which the evaluator gets) keeps 0; at 0 the workers get the run's config as it is."""
    from auv_torchrl.training.builders import collector_stage

    cfg = compose_tiny(["collector.start_intensity=0.2"])
    assert cfg.collector.flip_current_v == 0.5
    cfg.collector.start_frames = 200
    own = OmegaConf.to_container(cfg, resolve=True)
    for done in (0, 300):
        stage, _ = collector_stage(cfg, own, done)
        assert stage["current"]["flip_v_prob"] == 0.5 and stage["env"] == own["env"]
    assert own["current"]["flip_v_prob"] == 0.0
    cfg = compose_tiny(["collector.flip_current_v=0"])
    own = OmegaConf.to_container(cfg, resolve=True)
    assert collector_stage(cfg, own, 0) == (own, 400)


def test_eval_rounds_leave_a_camera_video(tiny_run):
    """eval.video: episode 0 of each round through the three 16 px cameras, 4x zoom, side by side."""
    import imageio.v3 as iio

    run_dir, _ = tiny_run
    res = json.loads((run_dir / "eval" / "step_400.json").read_text())
    frames = iio.imread(run_dir / "eval" / "step_400.gif", index=None)
    # the first episode's observations: one frame per step the episode lasted (the longest AUV), up to max_steps
    assert frames.shape[1:3] == (64, 3 * 64)
    assert 1 <= frames.shape[0] <= 40
    assert frames.shape[0] >= max(1, round(min(a["mean_steps"] for a in res["per_agent"])) // 2)
    assert frames.std() > 1.0, "the cameras show nothing"


def test_training_eval_equals_auv_eval_metrics(tiny_run):
    """The Evaluator's per-AUV metrics and end reasons are those of evaluation.evaluate_policy (auv-eval's path)
    on the same weights and seeds."""
    from auv_torchrl.agents import load_policy
    from auv_torchrl.envs import make_env
    from auv_torchrl.evaluation import evaluate_policy

    run_dir, _ = tiny_run
    cfg = OmegaConf.load(run_dir / "config.yaml")
    env = make_env(cfg)
    policy = load_policy(run_dir / "policy.pt", env)
    td = policy(env.reset())
    act = td.get(("agents", "action"))
    assert act.shape == (3, 6) and (act.sum(-1) == 1).all()
    ref = evaluate_policy(env, policy, 2, int(cfg.seed) + int(cfg.eval.seed_offset), record_example=False)
    mine = json.loads((run_dir / "eval" / "step_400.json").read_text())
    assert mine["per_agent"] == ref["per_agent"] and mine["end_reasons"] == ref["end_reasons"]
    assert sum(sum(row.values()) for row in ref["end_reasons"]) == 2 * 3
    env.close()


def test_policy_file_checks(tiny_run, tmp_path):
    from auv_torchrl.agents import load_policy
    from auv_torchrl.envs import make_env

    run_dir, _ = tiny_run
    with pytest.raises(CheckpointError, match="does not exist"):
        load_policy(tmp_path / "nope.pt")
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a torch file")
    with pytest.raises(CheckpointError, match="bad.pt"):
        load_policy(bad)
    env = make_env(["env.camera.size=32"])
    with pytest.raises(CheckpointError, match="camera.size=16"):
        load_policy(run_dir, env)
    env.close()


@pytest.mark.parametrize(
    "override, message",
    [
        (["algo.batch_size=2000"], "larger than buffer.size"),
        (["collector.num_workers=0"], "num_workers must be >= 1"),
        (["eval.episodes=0"], "eval.episodes must be >= 1"),
        (["eval.intensity=-0.5"], "eval.intensity must be >= 0"),
        (["collector.start_frames=200"], "start_intensity and collector.start_frames go together"),
        (["collector.start_intensity=0.2"], "start_intensity and collector.start_frames go together"),
        (
            ["collector.start_intensity=0.2", "collector.start_frames=150"],
            "start_frames=150 must be a multiple",
        ),
        (
            ["collector.start_intensity=0.2", "collector.start_frames=400"],
            r"in \[0, collector.total_frames=400\)",
        ),
        (["collector.start_intensity=-1", "collector.start_frames=200"], "start_intensity must be >= 0"),
        (["collector.flip_current_v=1.5"], r"flip_current_v must be a probability in \[0, 1\]"),
    ],
)
def test_incompatible_settings_fail_before_any_worker(override, message, tmp_path):
    from auv_torchrl.training.experiment import train

    with pytest.raises(ConfigError, match=message):
        train(compose_tiny(override), tmp_path / "run")
    assert not (tmp_path / "run").exists()


@pytest.mark.slow
def test_cli_bad_input_exit_2_one_line(tmp_path):
    proc = run_train([*TINY, "algo.batch_size=2000"], tmp_path / "a", timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "algo.batch_size=2000 is larger than buffer.size=1000" in proc.stderr
    assert not (tmp_path / "a").exists()  # refused before Hydra makes the run dir
    proc = run_train(["resume=" + str(tmp_path / "missing")], tmp_path / "c", timeout=120)
    assert proc.returncode == 2 and "no checkpoint found" in proc.stderr and "Traceback" not in proc.stderr


def test_corrupt_checkpoint_is_named(tiny_run, tmp_path):
    import shutil

    from auv_torchrl.training.checkpoints import resolve_resume

    run_dir, _ = tiny_run
    copy = tmp_path / "run"
    shutil.copytree(run_dir / "checkpoints", copy / "checkpoints")
    latest = copy / "checkpoints" / "checkpoint-000000000400"
    assert resolve_resume(copy) == latest
    (latest / "manifest.json").write_text("{not json")
    with pytest.raises(CheckpointError, match="checkpoint-000000000400"):
        resolve_resume(copy)


@pytest.mark.slow
@pytest.mark.parametrize("sync", ["true", "false"])
def test_dead_collector_worker_stops_training_with_named_error(tmp_path, sync):
    run_dir = tmp_path / "run"
    args = [*TINY, "collector.total_frames=100000", "eval.every_frames=0", "checkpoint.every_frames=100000"]
    args.append(f"collector.sync={sync}")
    env = dict(os.environ, MUJOCO_GL="egl", PYOPENGL_PLATFORM="egl", AUV_NO_PROGRESS="1")
    proc = subprocess.Popen(
        [PY, "-m", "auv_torchrl.train", *args, f"hydra.run.dir={run_dir}"],
        cwd=REPO,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        pids = _wait_for(lambda: _progress(run_dir).get("collector_pids"), 180)
        os.kill(pids[1], signal.SIGKILL)
        t0 = time.monotonic()
        _, err = proc.communicate(timeout=60)
        assert time.monotonic() - t0 < 30
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 2, err[-2000:]
    assert f"collector worker 1 (pid {pids[1]}" in err and "Traceback" not in err


def test_typo_is_named_at_composition():
    from hydra.errors import ConfigCompositionException

    with pytest.raises(ConfigCompositionException, match="updates_per_batchh"):
        compose_tiny(["algo.updates_per_batchh=3"])


def test_every_option_composes():
    from auv_torchrl.config import compose

    for algo in ("discrete_sac", "vhm_sac_paper"):
        for logger in ("csv", "wandb", "tensorboard"):
            for current in ("roms", "uniform", "none"):
                cfg = compose([f"algo={algo}", f"logger={logger}", f"current={current}"])
                assert cfg.logger.backend == logger
    cfg = compose(
        [
            "current.intensity_range=[0.0,1.0]",
            "model.cnn_channels=[8,16]",
            "model.mlp_cells=[64]",
            "buffer.compact=false",
            "collector.num_workers=1",
            "checkpoint.save_buffer=false",
        ]
    )
    assert list(cfg.current.intensity_range) == [0.0, 1.0]


def test_wandb_mode_does_not_leak_past_the_job(tmp_path, monkeypatch):
    from auv_torchrl.training.logging import make_logger, restore_wandb_mode

    monkeypatch.delenv("WANDB_MODE", raising=False)
    cfg = compose_tiny(["logger=wandb"])
    logger, saved = make_logger(cfg, tmp_path, {"seed": 0})
    try:
        assert os.environ.get("WANDB_MODE") in ("offline", "dryrun")
        logger.log_scalar("x", 1.0, step=1)
    finally:
        logger.shutdown()
        restore_wandb_mode(saved)
    assert "WANDB_MODE" not in os.environ
    assert list(tmp_path.rglob("*.wandb")), "no offline wandb run written"


def test_a_sweep_job_is_a_wandb_run_of_its_sweeps_group_tagged_with_its_stage(tmp_path, monkeypatch):
    from auv_torchrl.training.logging import make_logger, restore_wandb_mode

    monkeypatch.delenv("WANDB_MODE", raising=False)
    tags = ("intensity=0.5", "seed=0", "recipe=table1", "stage=warm")  # what training/recipe.py passes
    cfg = compose_tiny(["logger=wandb", "logger.group=table1"])
    logger, saved = make_logger(cfg, tmp_path, {"seed": 0}, tags=tags)
    try:
        run = logger.experiment
        assert run.group == "table1" and tuple(run.tags) == tags
    finally:
        logger.shutdown()
        restore_wandb_mode(saved)


def test_wandb_gets_the_eval_video(tmp_path, monkeypatch):
    import numpy as np

    from auv_torchrl.evaluation import write_gif
    from auv_torchrl.training.logging import log_eval_video, make_logger, restore_wandb_mode

    monkeypatch.delenv("WANDB_MODE", raising=False)
    gif = write_gif([np.full((8, 24, 3), v, np.uint8) for v in (0, 120, 240)], tmp_path / "step_1.gif")
    logger, saved = make_logger(compose_tiny(["logger=wandb"]), tmp_path, {"seed": 0})
    try:
        log_eval_video(logger, {"frames": 1, "video": str(gif)})
    finally:
        logger.shutdown()
        restore_wandb_mode(saved)
    assert list(tmp_path.rglob("media/videos/eval/video_*.gif")), "the video did not reach the wandb run"


def _progress(run_dir: Path) -> dict:
    try:
        return json.loads((run_dir / "progress.json").read_text())
    except (OSError, ValueError):
        return {}


def _wait_for(fn, timeout):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        val = fn()
        if val:
            return val
        time.sleep(0.2)
    raise AssertionError("timed out waiting")


@pytest.mark.slow
def test_sigkill_loses_at_most_one_checkpoint_interval_and_resume_restores(tmp_path):
    from torchrl.checkpoint import Checkpoint

    run_dir = tmp_path / "run"
    every = 200
    args = [*TINY, "collector.total_frames=1200", f"checkpoint.every_frames={every}", "eval.every_frames=0"]
    env = dict(os.environ, MUJOCO_GL="egl", PYOPENGL_PLATFORM="egl", AUV_NO_PROGRESS="1")
    proc = subprocess.Popen(
        [PY, "-m", "auv_torchrl.train", *args, f"hydra.run.dir={run_dir}"],
        cwd=REPO,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        _wait_for(lambda: _progress(run_dir).get("frames", 0) >= 700, 240)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    killed_at = _progress(run_dir)["frames"]
    from auv_torchrl.training.checkpoints import resolve_resume

    ckpt = resolve_resume(run_dir)
    saved = Checkpoint.read_component(ckpt, "run_state")
    assert killed_at - saved["frames"] <= every, (killed_at, saved)
    # resume without collecting more: the final policy is exactly the checkpointed actor
    proc = run_train(
        [f"resume={run_dir}", f"collector.total_frames={saved['frames']}", "eval.every_frames=0"],
        tmp_path / "resume1",
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert f"at step {saved['frames']}" in proc.stderr + proc.stdout
    from auv_torchrl.agents.policy_io import read_policy_file

    policy = read_policy_file(run_dir / "policy.pt")["state_dict"]
    agents_state = Checkpoint.read_component(ckpt, "agents")
    for k, v in policy.items():
        torch.testing.assert_close(v, agents_state[f"actor.{k}"], rtol=0, atol=0)
    # resume to the end: counters continue from the checkpoint
    proc = run_train([f"resume={run_dir}"], tmp_path / "resume2")
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["frames"] == 1200 and summary["updates"] > saved["updates"]
    # the wall time goes on from the checkpoint's: the killed part's plus this part's loop
    progress = _progress(run_dir)
    assert saved["train_seconds"] > 0
    assert progress["train_seconds"] >= saved["train_seconds"] + sum(progress["seconds"].values()) - 1.0


def test_init_from_loads_another_runs_agents(tiny_run):
    """init_from: the networks, target critics and temperatures of the run's newest checkpoint, exactly."""
    from torchrl.checkpoint import Checkpoint

    from auv_torchrl.training.builders import make_agents
    from auv_torchrl.training.checkpoints import load_init_agents, resolve_resume

    run_dir, _ = tiny_run
    cfg = compose_tiny()
    saved = Checkpoint.read_component(resolve_resume(run_dir), "agents")
    agents = make_agents(cfg)
    fresh = {k: v.clone() for k, v in agents.state_dict().items()}
    assert load_init_agents(agents, run_dir) == resolve_resume(run_dir)
    loaded = agents.state_dict()
    assert loaded.keys() == saved.keys()
    assert all(torch.equal(loaded[k], saved[k]) for k in saved)
    assert any(not torch.equal(fresh[k], saved[k]) for k in saved)  # training changed them: not a no-op


@pytest.mark.slow
def test_actor_ema_run_exports_and_checkpoints_the_averaged_actors(tiny_run, tmp_path):
    """algo.actor_ema on a warm start from a run without it: its average starts at that run's actors, the
    checkpoints keep it, and policy.pt and a checkpoint's export are the averaged actors, not the learner's."""
    from torchrl.checkpoint import Checkpoint

    from auv_torchrl.agents.policy_io import read_policy_file
    from auv_torchrl.training.checkpoints import resolve_resume
    from auv_torchrl.training.export import export_policy

    run_dir = tmp_path / "ema"
    proc = run_train([*TINY, "algo.actor_ema=0.9", f"init_from={tiny_run[0]}"], run_dir)
    assert proc.returncode == 0, proc.stderr[-3000:]
    state = Checkpoint.read_component(resolve_resume(run_dir), "agents")
    avg = {k[len("avg_actor.") :]: v for k, v in state.items() if k.startswith("avg_actor.")}
    learner = {k[len("actor.") :]: v for k, v in state.items() if k.startswith("actor.")}
    assert avg.keys() == learner.keys() and any(not torch.equal(avg[k], learner[k]) for k in avg)
    shipped = read_policy_file(run_dir / "policy.pt")["state_dict"]
    assert all(torch.equal(shipped[k], avg[k]) for k in avg)
    export_policy(resolve_resume(run_dir), tmp_path / "export")
    exported = read_policy_file(tmp_path / "export" / "policy.pt")["state_dict"]
    assert all(torch.equal(exported[k], avg[k]) for k in avg)


def test_init_from_bad_checkpoint_is_named_before_the_run_dir(tiny_run, tmp_path):
    from auv_torchrl.training.experiment import train

    run_dir, _ = tiny_run
    with pytest.raises(CheckpointError, match="do not fit this run's networks"):
        train(compose_tiny(["env.camera.size=32", f"init_from={run_dir}"]), tmp_path / "a")
    with pytest.raises(CheckpointError, match="no checkpoint found"):
        train(compose_tiny([f"init_from={tmp_path / 'missing'}"]), tmp_path / "b")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_export_any_checkpoint_as_a_policy(tiny_run, tmp_path):
    """The newest checkpoint exports to the run's own policy.pt, exactly; an earlier one to other weights."""
    from auv_torchrl.agents.policy_io import read_policy_file
    from auv_torchrl.training.export import main

    run_dir, _ = tiny_run
    final = read_policy_file(run_dir / "policy.pt")
    ck = run_dir / "checkpoints"
    pairs = [str(ck / "checkpoint-000000000400"), str(tmp_path / "p400")]
    pairs += [str(ck / "checkpoint-000000000200"), str(tmp_path / "p200")]
    assert main(pairs) == 0  # two exports in one process
    p400, p200 = (read_policy_file(tmp_path / d / "policy.pt") for d in ("p400", "p200"))
    assert p400["spec"] == final["spec"] and p400["meta"]["frames"] == 400 and p200["meta"]["frames"] == 200
    assert all(torch.equal(p400["state_dict"][k], v) for k, v in final["state_dict"].items())
    assert any(not torch.equal(p200["state_dict"][k], v) for k, v in final["state_dict"].items())
    assert (tmp_path / "p200" / "config.yaml").read_text() == (run_dir / "config.yaml").read_text()


def test_export_of_a_missing_checkpoint_is_named_and_writes_nothing(tmp_path, capsys):
    from auv_torchrl.training.export import main

    assert main([str(tmp_path / "nope"), str(tmp_path / "out")]) == 2
    assert "no checkpoint found" in capsys.readouterr().err and not (tmp_path / "out").exists()
    with pytest.raises(SystemExit):
        main([str(tmp_path / "nope"), str(tmp_path / "out"), str(tmp_path / "third")])
    assert "odd number of paths" in capsys.readouterr().err and not (tmp_path / "out").exists()


def _validated(tiny_run, tmp_path, ckpt: str, offset=2000000, intensity=0.5, name="val.json"):
    """Export one of the tiny run's checkpoints (once) and evaluate it with auv-eval's own code (2 episodes)."""
    from auv_torchrl.config import compose
    from auv_torchrl.evaluate import run
    from auv_torchrl.training.export import export_policy

    out = tmp_path / f"{ckpt}_{offset}"
    if not (out / "policy.pt").is_file():
        export_policy(tiny_run[0] / "checkpoints" / f"checkpoint-{int(ckpt):012d}", out)
    cfg = compose(
        ["policy=checkpoint", "eval.episodes=2", f"eval.seed_offset={offset}", f"eval.output={out}/{name}",
         "env.camera.size=16", "env.max_steps=40", f"current.intensity={intensity}"],
        config_name="evaluate",
    )  # fmt: skip
    cfg.checkpoint = str(out / "policy.pt")
    run(cfg)
    return out


def test_best_whole_candidate_over_several_intensities_by_its_mean(tiny_run, tmp_path, capsys):
    """Results of one candidate at several intensities make one score, their mean: the candidate best at
    one intensity loses to the one best over both; a candidate missing an intensity is refused."""
    from auv_torchrl.training.select import main

    p200, p400 = (_validated(tiny_run, tmp_path, c, intensity=0.25, name="v25.json") for c in ("200", "400"))
    for p in (p200, p400):
        _validated(tiny_run, tmp_path, p.name.split("_")[0], intensity=1.0, name="v100.json")
    a25 = _with_rates(p200 / "v25.json", [1.0, 1.0, 1.0], tmp_path / "a25.json")
    b25 = _with_rates(p400 / "v25.json", [0.5, 1.0, 0.5], tmp_path / "b25.json")
    a100 = _with_rates(p200 / "v100.json", [0.0, 0.5, 0.0], tmp_path / "a100.json")
    b100 = _with_rates(p400 / "v100.json", [1.0, 0.5, 1.0], tmp_path / "b100.json")
    capsys.readouterr()
    assert main(["--best", str(a25), str(b25)]) == 0
    assert capsys.readouterr().out.strip() == str(p200)  # 0.25 m/s alone: 200
    assert main(["--best", str(a25), str(a100), str(b25), str(b100)]) == 0
    assert capsys.readouterr().out.strip() == str(p400)  # mean over both: 0.5 vs 0.83
    assert main([str(tmp_path / "sel"), str(a25), str(a100), str(b25), str(b100)]) == 0
    chosen = json.loads((tmp_path / "sel" / "chosen.json").read_text())
    assert chosen["intensity"] == [0.25, 1.0]
    assert chosen["candidates"] == [[str(a25), str(a100)], [str(b25), str(b100)]]
    assert chosen["agents"][0]["validation"] == [str(b25), str(b100)]
    # per AUV over both: 200 gives 0.5 / 0.75 / 0.5, 400 gives 0.75 / 0.75 / 0.75 (AUV2 tied: the higher mean)
    assert [x["policy"] for x in chosen["agents"]] == [str(p400 / "policy.pt")] * 3
    capsys.readouterr()
    assert main(["--summary", str(tmp_path / "sel" / "chosen.json")]) == 0  # sel's job dir: tmp_path
    summary = json.loads(capsys.readouterr().out)
    assert summary["chosen per AUV"] == [f"job {p400.name}"] * 3
    assert summary["candidates"][f"job {p200.name}"]["1.0"]["per_agent"] == [0.0, 0.5, 0.0]
    assert summary["candidates"][f"job {p400.name}"]["0.25"] == {"mean": 0.6667, "per_agent": [0.5, 1.0, 0.5],
                                                                "episodes": 2}  # fmt: skip
    assert main(["--summary", str(tmp_path / "none.json")]) == 2
    assert "none.json does not exist" in capsys.readouterr().err
    assert main(["--best", str(a25), str(a100), str(b25)]) == 2
    assert "not evaluated at the same intensities" in capsys.readouterr().err
    assert main(["--best", str(a25), str(a25), str(b25), str(b100)]) == 2
    assert "two results at one intensity" in capsys.readouterr().err


def _with_rates(path: Path, rates, dest: Path) -> Path:
    res = json.loads(path.read_text())
    for a, r in zip(res["per_agent"], rates, strict=True):
        a["success_rate"] = r
    res["mean_success_rate"] = sum(rates) / len(rates)
    dest.write_text(json.dumps(res))
    return dest


def test_per_auv_choice_takes_each_auvs_actor_from_its_best_candidate(tiny_run, tmp_path):
    """AUV i of the composed policy is AUV i of the candidate its validation rate picked, weights and actions."""
    from auv_torchrl.agents import load_policy
    from auv_torchrl.agents.policy_io import read_policy_file
    from auv_torchrl.envs import make_env
    from auv_torchrl.training.select import main

    p200, p400 = (_validated(tiny_run, tmp_path, c) for c in ("200", "400"))
    # AUV1: 200 is better; AUV2: 400 is; AUV3: a tie in rate and mean goes to the later candidate (400)
    a = _with_rates(p200 / "val.json", [1.0, 0.0, 0.5], tmp_path / "a.json")
    b = _with_rates(p400 / "val.json", [0.5, 1.0, 0.5], tmp_path / "b.json")
    assert main([str(tmp_path / "sel"), str(a), str(b)]) == 0
    chosen = json.loads((tmp_path / "sel" / "chosen.json").read_text())
    assert [x["policy"] for x in chosen["agents"]] == [str(p / "policy.pt") for p in (p200, p400, p400)]
    assert chosen["seed_offset"] == 2000000 and chosen["episodes"] == 2
    mixed, src = read_policy_file(tmp_path / "sel"), [read_policy_file(p) for p in (p200, p400, p400)]
    stacked = [k for k in mixed["state_dict"] if ".params." in k]
    assert stacked and mixed["spec"] == src[0]["spec"]
    for k, v in mixed["state_dict"].items():
        rows = (
            [s["state_dict"][k][i] for i, s in enumerate(src)] if k in stacked else [src[0]["state_dict"][k]]
        )
        assert all(torch.equal(v[i] if k in stacked else v, r) for i, r in enumerate(rows)), k
    assert any(not torch.equal(src[0]["state_dict"][k], src[1]["state_dict"][k]) for k in stacked)
    assert (tmp_path / "sel" / "config.yaml").read_text() == (p200 / "config.yaml").read_text()
    # acting: each AUV's action is its source's on the same observation
    env = make_env(OmegaConf.load(tiny_run[0] / "config.yaml"))
    td = env.reset()
    logits = [
        load_policy(p, env).actor(td.clone()).get(("agents", "logits"))
        for p in (tmp_path / "sel", p200, p400)
    ]
    env.close()
    assert torch.equal(logits[0][0], logits[1][0]) and torch.equal(logits[0][1:], logits[2][1:])


def test_per_auv_choice_bad_input_is_named_and_writes_nothing(tiny_run, tmp_path, capsys):
    from auv_torchrl.agents.policy_io import compose_policy, read_policy_file
    from auv_torchrl.errors import CheckpointError
    from auv_torchrl.training.select import main

    p200, other = _validated(tiny_run, tmp_path, "200"), _validated(tiny_run, tmp_path, "400", offset=3000000)
    out = tmp_path / "sel"
    assert main([str(out), str(p200 / "val.json"), str(other / "val.json")]) == 2
    assert "not evaluated on the same episodes (seed_offset: 3000000 vs 2000000)" in capsys.readouterr().err
    (tmp_path / "x.json").write_text(json.dumps({"policy": "checkpoint", "per_agent": []}))
    assert main([str(out), str(tmp_path / "x.json")]) == 2
    assert "x.json is not an auv-eval result" in capsys.readouterr().err
    assert not out.exists()
    wrong = read_policy_file(p200)
    wrong["spec"] = {**wrong["spec"], "image_size": 32}
    torch.save(wrong, tmp_path / "wrong.pt")
    with pytest.raises(CheckpointError, match="wrong.pt has network spec"):
        compose_policy(out / "policy.pt", [p200, p200, tmp_path / "wrong.pt"])
    with pytest.raises(CheckpointError, match="2 sources for 3 AUVs"):
        compose_policy(out / "policy.pt", [p200, p200])
    assert not out.exists()
    # another current group (beyond the intensity) is other episodes too
    res = json.loads((p200 / "val.json").read_text())
    res["config"]["current"] = {**res["config"]["current"], "scale": 2.0}
    res["config"]["checkpoint"] = str(other / "policy.pt")
    (tmp_path / "cur.json").write_text(json.dumps(res))
    assert main([str(out), str(p200 / "val.json"), str(tmp_path / "cur.json")]) == 2
    assert "(current: " in capsys.readouterr().err
    # a failure while composing (a candidate's policy.pt of another network) leaves neither OUT_DIR nor a
    # temporary dir beside it, and a rerun over an old choice replaces it whole or not at all
    (tmp_path / "w").mkdir()
    torch.save(wrong, tmp_path / "w" / "policy.pt")
    res = json.loads((p200 / "val.json").read_text())
    res["config"]["checkpoint"] = str(tmp_path / "w" / "policy.pt")
    bad = _with_rates(p200 / "val.json", [0.0, 0.0, 1.0], tmp_path / "low.json")
    (tmp_path / "wrong.json").write_text(
        json.dumps({**res, "per_agent": json.loads(bad.read_text())["per_agent"]})
    )
    good = _with_rates(p200 / "val.json", [1.0, 1.0, 0.0], tmp_path / "good.json")  # AUV3 from the wrong one
    assert main([str(out), str(good), str(tmp_path / "wrong.json")]) == 2
    assert "network spec" in capsys.readouterr().err
    assert not out.exists() and not list(tmp_path.glob(".sel.*"))
    assert main([str(out), str(good)]) == 0
    before = (out / "chosen.json").read_text()
    assert main([str(out), str(good), str(tmp_path / "wrong.json")]) == 2
    assert (out / "chosen.json").read_text() == before and not list(tmp_path.glob(".sel.*"))


@pytest.mark.slow
def test_a_start_stage_shared_by_two_intensities_forks_bit_identically(tmp_path):
    """Runs that differ only in current.intensity share their start stage exactly (their training-time
    evaluations, at their own intensity, change nothing), so one run's checkpoint at collector.start_frames,
    resumed with the other intensity, is the other run (every weight equal)."""
    import shutil

    stage = ["collector.start_intensity=0.5", "collector.start_frames=200"]  # evaluated at 200 and 400
    for inten in ("1.0", "0.75"):
        proc = run_train([*TINY, *stage, f"current.intensity={inten}"], tmp_path / f"i{inten}")
        assert proc.returncode == 0, proc.stderr[-3000:]
    fork = tmp_path / "fork"
    (fork / "checkpoints").mkdir(parents=True)
    shutil.copytree(
        tmp_path / "i1.0" / "checkpoints" / "checkpoint-000000000200",
        fork / "checkpoints" / "checkpoint-000000000200",
    )
    proc = run_train([f"resume={fork}", "current.intensity=0.75"])
    assert proc.returncode == 0, proc.stderr[-3000:]
    weights = {k: torch.load(tmp_path / k / "policy.pt")["state_dict"] for k in ("i1.0", "i0.75", "fork")}
    assert all(torch.equal(weights["fork"][k], v) for k, v in weights["i0.75"].items())
    assert not all(torch.equal(weights["i1.0"][k], v) for k, v in weights["i0.75"].items())


def test_a_run_saved_before_new_keys_resumes_with_their_defaults(tmp_path):
    """A checkpoint's config from before collector.start_* and flip_current_v existed (and with a key removed
    since) resumes: the new keys take their composed values, except flip_current_v, which keeps the 0 the run
    trained with unless overridden; every saved value is kept, and the config checks pass."""
    from auv_torchrl.train import with_new_keys
    from auv_torchrl.training.validate import check_config

    composed = compose_tiny()
    assert composed.collector.flip_current_v == 0.5
    old = OmegaConf.to_container(composed, resolve=True)
    for key in ("start_intensity", "start_frames", "flip_current_v"):
        del old["collector"][key]
    old["collector"].update(sync=False, worker_timeout_s=30.0)
    with pytest.raises(Exception, match="start_frames"):
        check_config(OmegaConf.create(old))
    resumed = with_new_keys(OmegaConf.create(old), composed)
    check_config(resumed)
    assert resumed.collector.start_frames == 0 and resumed.collector.start_intensity is None
    assert resumed.collector.sync is False and resumed.collector.worker_timeout_s == 30.0
    assert resumed.collector.flip_current_v == 0.0
    # a key given on the command line reaches the saved config through torchrl's resume_config, as in auv-train
    from torchrl.checkpoint import Checkpoint, resume_config

    path = Checkpoint(config=old).save(tmp_path / "checkpoint")
    given = resume_config(composed, path, overrides=["collector.flip_current_v=0.25"])
    resumed = with_new_keys(given, compose_tiny(["collector.flip_current_v=0.25"]))
    assert resumed.collector.flip_current_v == 0.25


@pytest.mark.slow
def test_ctrl_c_checkpoints_at_the_steps_end_and_resume_records_where_it_went_on(tmp_path):
    """SIGINT to the process group, as a terminal's Ctrl-C: the workers are not killed under the learner."""
    run_dir = tmp_path / "run"
    args = [*TINY, "collector.total_frames=1200", "eval.every_frames=0"]
    env = dict(os.environ, MUJOCO_GL="egl", PYOPENGL_PLATFORM="egl", AUV_NO_PROGRESS="1")
    proc = subprocess.Popen([PY, "-m", "auv_torchrl.train", *args, f"hydra.run.dir={run_dir}"], cwd=REPO,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)  # fmt: skip
    _wait_for(lambda: _progress(run_dir).get("frames", 0) >= 500, 240)
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGINT, out[-2000:] + err[-3000:]
    stopped = _progress(run_dir)["frames"]
    assert f"auv-train: stopped by SIGINT at {stopped} frames" in err
    assert "Traceback" not in err  # one message, no worker dying under it
    assert (run_dir / "checkpoints" / f"checkpoint-{stopped:012d}").is_dir()
    proc = run_train([f"resume={run_dir}"], tmp_path / "again")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert _progress(run_dir)["resumed_from_frames"] == stopped


@pytest.mark.slow
def test_sigterm_mid_evaluation_round_stops_with_one_message_and_no_traceback(tmp_path):
    """SIGTERM to the process group while the training-time evaluator plays a round: the round is cut short
    with one line, and its worker's going is not a traceback (torchrl's evaluator thread raises then)."""
    run_dir = tmp_path / "run"
    args = [*TINY, "collector.total_frames=4000", "eval.every_frames=200", "eval.episodes=1000"]
    env = dict(os.environ, MUJOCO_GL="egl", PYOPENGL_PLATFORM="egl", AUV_NO_PROGRESS="1")
    proc = subprocess.Popen([PY, "-m", "auv_torchrl.train", *args, f"hydra.run.dir={run_dir}"], cwd=REPO,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)  # fmt: skip
    try:
        _wait_for(lambda: _progress(run_dir).get("frames", 0) >= 600, 240)
        assert not list((run_dir / "eval").glob("step_*.json"))  # 1000 episodes: the round at 200 plays on
        os.killpg(proc.pid, signal.SIGTERM)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 128 + signal.SIGTERM, out[-2000:] + err[-3000:]
    stopped = _progress(run_dir)["frames"]
    cut = err.find("auv-train: the evaluation round at 200 frames was cut short as the job stopped")
    assert 0 <= cut < err.find(f"auv-train: stopped by SIGTERM at {stopped} frames; checkpoint"), err[-3000:]
    assert "Traceback" not in err, err[-3000:]
    assert not (run_dir / "eval" / "step_200.json").exists()


def test_errors_of_keeps_the_named_threads_errors_and_passes_on_the_others(monkeypatch):
    import threading

    from auv_torchrl.training.evaluator import errors_of

    seen = []

    def fake(args):
        seen.append(args.thread.name)

    monkeypatch.setattr(threading, "excepthook", fake)

    def fail(msg):
        raise RuntimeError(msg)

    ours = threading.Thread(target=fail, args=("worker 0 went\nmore",), name="ours")
    other = threading.Thread(target=fail, args=("other",), name="other")
    with errors_of({ours}) as caught:
        for t in (ours, other):
            t.start()
            t.join()
    assert caught == ["RuntimeError: worker 0 went"] and seen == ["other"]
    assert threading.excepthook is fake


def test_the_evaluators_thread_names_train_evaluator_reads_are_torchrls(tmp_path):
    """TrainEvaluator.threads reads torchrl's private Evaluator._async_thread and its backend's _thread."""
    from auv_torchrl.training.builders import make_evaluator

    cfg = compose_tiny()
    ev = make_evaluator(cfg, OmegaConf.to_container(cfg, resolve=True), tmp_path)
    try:
        assert ev.evaluator._async_thread is None and ev.evaluator._backend._thread is None
        assert ev.threads() == []
    finally:
        ev.shutdown()


def test_ship_puts_policy_config_and_source_into_the_package_dir(tiny_run, tmp_path, capsys):
    from auv_torchrl.agents.policy_io import compose_policy, read_policy_file
    from auv_torchrl.training.ship import main

    run_dir, dest = tiny_run[0], tmp_path / "pretrained"
    args = [str(run_dir), "--command", "auv-train x", "--chosen", "last", "--dest", str(dest)]
    assert main([*args, "--commit", "abc"]) == 2 and "40-hex" in capsys.readouterr().err
    assert not dest.exists()
    assert main([*args, "--commit", "0" * 40]) == 0
    source = json.loads((dest / "SOURCE.json").read_text())
    shipped, trained = read_policy_file(dest / "policy.pt"), read_policy_file(run_dir / "policy.pt")
    assert source["frames"] == trained["meta"]["frames"] == 400 and source["command"] == "auv-train x"
    assert all(torch.equal(shipped["state_dict"][k], v) for k, v in trained["state_dict"].items())
    assert OmegaConf.load(dest / "config.yaml") == OmegaConf.load(run_dir / "config.yaml")
    assert sorted(p.name for p in dest.iterdir()) == ["SOURCE.json", "config.yaml", "policy.pt"]
    # a composed policy (recipe.select=agent): no frames of its own, each AUV's actor named instead
    composed = tmp_path / "chosen"
    composed.mkdir()
    picks = [str(run_dir / "policy.pt")] * 3
    compose_policy(composed / "policy.pt", picks, meta={"selected": [{"policy": p} for p in picks]})
    shutil.copyfile(run_dir / "config.yaml", composed / "config.yaml")
    assert (
        main([str(composed), *args[1:], "--commit", "0" * 40]) == 0 and "3 actors" in capsys.readouterr().out
    )
    source = json.loads((dest / "SOURCE.json").read_text())
    assert source["frames"] is None  # the actors' paths are relative to the folder above the sweep's job
    assert source["actors"] == [str((run_dir / "policy.pt").relative_to(tmp_path.parent))] * 3


def test_recipe_evaluations_in_two_processes_equal_those_played_in_turn(tmp_path):
    """recipe.eval_workers=2: the evaluations run in spawned processes; one refused there is raised here with
    its message, the running one's whole result is kept (and equals the same evaluation played in turn here),
    and the queued ones are dropped."""
    from auv_torchrl.training.choose import evaluate_all

    good, bad, here = tmp_path / "good.json", tmp_path / "bad.json", tmp_path / "here.json"
    queued = [tmp_path / f"queued{k}.json" for k in range(8)]  # the pool hands ~4 to its workers at once
    with pytest.raises(ConfigError, match="intensity"):
        evaluate_all(
            compose_tiny(["recipe.eval_workers=2"]),
            [("los", -1.0, 2, 1000000, bad), ("los", 1.0, 2, 1000000, good)]
            + [("los", 1.0, 1, 1000000, q) for q in queued],
        )
    assert not bad.exists() and not queued[-1].exists()  # the error stops the evaluations still queued
    evaluate_all(compose_tiny(["recipe.eval_workers=1"]), [("los", 1.0, 2, 1000000, here)])
    mine, theirs = json.loads(good.read_text()), json.loads(here.read_text())
    assert mine["intensity"] == theirs["intensity"] == 1.0 and mine["per_agent"] == theirs["per_agent"]
