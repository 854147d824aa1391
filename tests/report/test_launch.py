"""The sweep's configs: launchers, experiment presets and recipes compose as documented; contradictions are named."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from hydra import compose, initialize_config_dir
from hydra.errors import MissingConfigException

from auv_torchrl.config import CONF_DIR, register_configs
from auv_torchrl.errors import ConfigError
from auv_torchrl.training.recipe import check_recipe, claim

REPO = Path(__file__).resolve().parents[2]


def _compose(overrides, name="config"):
    register_configs()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(name, overrides=overrides, return_hydra_config=True)


@pytest.mark.parametrize("name", ["config", "evaluate"])
def test_default_launcher_runs_n_jobs_at_once_in_fresh_processes(monkeypatch, name):
    monkeypatch.setenv("AUV_N_JOBS", "3")
    cfg = _compose([], name)
    assert cfg.hydra.launcher._target_ == "hydra_plugins.auv_torchrl_launcher.LocalParallelLauncher"
    assert cfg.hydra.launcher.n_jobs == 3


def test_experiment_table1_is_the_default_recipe_in_one_sweep_dir():
    cfg = _compose(["experiment=table1", "current.intensity=0.75", "seed=2"])
    assert cfg.hydra.sweep.dir == "multirun/table1"
    assert cfg.hydra.sweep.subdir == "sac_i0.75_s2"
    r = cfg.recipe
    assert (r.start_intensity, r.start_frames, r.warm_frames, r.warmup_updates) == (0.5, 240000, 100000, 2000)
    assert (r.select, r.val_episodes, r.val_seed_offset, r.keep, r.episodes, r.flip) == (
        "agent", 50, 2000000, 3, 150, 0.5,
    )  # fmt: skip
    assert cfg.collector.flip_current_v == 0.5 and cfg.checkpoint.keep == 3  # every stage follows the recipe
    check_recipe(cfg)


def test_robust_preset_is_the_warm_start_at_1_ms_chosen_per_auv_over_the_four_intensities():
    cfg = _compose(["experiment=robust"])
    r = cfg.recipe
    assert (r.start_intensity, r.start_frames, r.warm_frames, r.warmup_updates) == (0.5, 240000, 100000, 2000)
    assert (
        cfg.current.intensity == 1.0 and cfg.current.intensity_range is None
    )  # the warm run's fixed current
    assert (r.select, r.keep, r.val_episodes, r.episodes, r.flip) == ("agent", 3, 50, 150, 0.5)
    assert list(r.val_intensities) == list(r.eval_intensities) == [0.25, 0.5, 0.75, 1.0]
    assert cfg.eval.intensity == 0.5  # the learning curve at the letter's 0.5 m/s
    assert r.eval_workers == 2  # the 2-core machine's evaluations two at a time
    check_recipe(cfg)


def test_stage_key_is_unchanged_by_an_unset_eval_intensity_or_actor_ema():
    """Stages cached before eval.intensity existed keep their hash while it is null; set, it makes another."""
    from omegaconf import OmegaConf

    from auv_torchrl.config import compose as compose_cfg
    from auv_torchrl.training.stages import stage_config, stage_key

    stage = stage_config(compose_cfg(["experiment=table1"]))
    key = stage_key(stage)
    before = OmegaConf.create(OmegaConf.to_container(stage, resolve=True))  # a stage's config before the keys
    del before.eval["intensity"]
    del before.algo["actor_ema"]
    assert stage_key(before) == key
    assert stage_key(stage_config(compose_cfg(["experiment=table1", "eval.intensity=0.5"]))) != key
    assert stage_key(stage_config(compose_cfg(["experiment=table1", "algo.actor_ema=0.999"]))) != key


def test_warm_keys_set_the_warm_run_and_leave_the_stage_alone():
    """recipe.warm_keep and recipe.warm_actor_ema change the job's checkpoint.keep and algo.actor_ema only: the
    stage (its config, its cache key) is the same, so such a job reuses the seed's stage."""
    from auv_torchrl.config import compose as compose_cfg
    from auv_torchrl.training.recipe import job_config
    from auv_torchrl.training.stages import stage_config, stage_key

    base, more = compose_cfg(["experiment=robust"]), compose_cfg(["experiment=robust", "recipe.warm_keep=6"])
    check_recipe(more)
    assert job_config(base, {"start": "s"}).checkpoint.keep == 3
    assert job_config(more, {"start": "s"}).checkpoint.keep == 6
    assert stage_config(more).checkpoint.keep == 3
    assert stage_key(stage_config(more)) == stage_key(stage_config(base))
    ema = compose_cfg(["experiment=robust", "recipe.warm_actor_ema=0.999"])
    check_recipe(ema)  # the job's config too: algo.actor_ema in range
    assert (
        job_config(ema, {"start": "s"}).algo.actor_ema == 0.999 and stage_config(ema).algo.actor_ema is None
    )
    assert stage_key(stage_config(ema)) == stage_key(stage_config(base))


def test_warm_algo_sets_the_warm_run_s_algo_keys_only():
    """recipe.warm_algo sets algo keys of the warm-started job (here its target entropy); the stage and its
    cache key stay as they are."""
    from auv_torchrl.config import compose as compose_cfg
    from auv_torchrl.training.recipe import job_config
    from auv_torchrl.training.stages import stage_config, stage_key

    base = compose_cfg(["experiment=robust"])
    cfg = compose_cfg(["experiment=robust", "+recipe.warm_algo.target_entropy=0.54"])
    check_recipe(cfg)
    assert job_config(cfg, {"start": "s"}).algo.target_entropy == 0.54
    assert (
        stage_config(cfg).algo.target_entropy is None
        and job_config(base, {"start": "s"}).algo.target_entropy is None
    )
    assert stage_key(stage_config(cfg)) == stage_key(stage_config(base))


def test_start_val_episodes_keeps_the_stage_and_its_key():
    """recipe.val_episodes=100 with recipe.start_val_episodes=50 validates the job's candidates on 100 episodes
    and leaves the stage's choice (50) and its cache key as they were; without it the stage is another."""
    from auv_torchrl.config import compose as compose_cfg
    from auv_torchrl.training.stages import stage_config, stage_key

    base = compose_cfg(["experiment=robust"])
    more = compose_cfg(["experiment=robust", "recipe.val_episodes=100", "recipe.start_val_episodes=50"])
    check_recipe(more)
    assert stage_config(more).recipe.val_episodes == 50 and more.recipe.val_episodes == 100
    assert stage_key(stage_config(more)) == stage_key(stage_config(base))
    assert stage_key(
        stage_config(compose_cfg(["experiment=robust", "recipe.val_episodes=100"]))
    ) != stage_key(stage_config(base))


def test_a_job_reuses_the_stage_s_validation_only_on_the_same_episodes(tmp_path):
    """At the start intensity a job reads the stage's own validation result, unless the stage's choice played
    another number of episodes (recipe.start_val_episodes): then the job's own result in JOB/select."""
    from auv_torchrl.config import compose as compose_cfg
    from auv_torchrl.training.recipe import validation

    cand, job = tmp_path / "stage" / "select" / "checkpoint-1", tmp_path / "job"
    (job / "select").mkdir(parents=True)
    cand.mkdir(parents=True)
    for path in (cand / "validation_i0.5.json", job / "select" / "stage-checkpoint-1_i0.5.json"):
        path.write_text("{}")  # both there: nothing is played
    stage = {"candidates": [cand]}
    overrides = ["experiment=robust", "recipe.val_intensities=[0.5]"]
    assert validation(compose_cfg(overrides), job, stage) == [cand / "validation_i0.5.json"]
    other = compose_cfg([*overrides, "recipe.val_episodes=100", "recipe.start_val_episodes=50"])
    assert validation(other, job, stage) == [job / "select" / "stage-checkpoint-1_i0.5.json"]


def test_stage_candidates_false_validates_the_job_s_checkpoints_only(tmp_path):
    """recipe.stage_candidates=false leaves the stage's kept checkpoints out of the job's choice: none of them is
    validated (nothing is written for them), the job's own are; the stage and its cache key are unchanged."""
    from auv_torchrl.config import compose as compose_cfg
    from auv_torchrl.training.recipe import validation
    from auv_torchrl.training.stages import stage_config, stage_key

    cand, job = tmp_path / "stage" / "select" / "checkpoint-1", tmp_path / "job"
    own = job / "select" / "checkpoint-2"
    for d in (cand, own):
        d.mkdir(parents=True)
    (job / "checkpoints" / "checkpoint-2").mkdir(parents=True)
    (own / "policy.pt").write_text("")  # exported already
    (own / "validation_i1.0.json").write_text("{}")  # there already: nothing is played
    (job / "select" / "stage-checkpoint-1_i1.0.json").write_text("{}")
    stage = {"candidates": [cand]}
    overrides = ["experiment=robust", "recipe.val_intensities=[1.0]"]
    both, warm_only = compose_cfg(overrides), compose_cfg([*overrides, "recipe.stage_candidates=false"])
    check_recipe(warm_only)
    assert validation(both, job, stage) == [
        job / "select" / "stage-checkpoint-1_i1.0.json",
        own / "validation_i1.0.json",
    ]
    assert validation(warm_only, job, stage) == [own / "validation_i1.0.json"]
    assert stage_key(stage_config(warm_only)) == stage_key(stage_config(both))


def test_plain_recipe_is_make_train():
    cfg = _compose([])
    assert cfg.recipe.name == "plain" and cfg.recipe.start_intensity is None
    assert cfg.recipe.select == "none" and cfg.recipe.episodes == 0
    check_recipe(cfg)


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["recipe.select=best"], "recipe.select must be one of none | policy | agent"),
        (["recipe.policy=pid"], "recipe.policy must be one of sac | los | random"),
        (["recipe.warm_frames=1000"], "recipe.warm_frames needs recipe.start_intensity"),
        (["recipe.start_frames=1000"], "recipe.start_frames needs recipe.start_intensity"),
        (["experiment=table1", "init_from=/some/run"], "init_from and recipe.start_intensity"),
        (["experiment=table1", "collector.start_intensity=0.2", "collector.start_frames=1000"],
         "collector.start_intensity (a start stage inside one run)"),
        (["experiment=table1", "recipe.start_frames=0"], "recipe.start_intensity needs recipe.start_frames"),
        (["experiment=table1", "recipe.val_episodes=0"], "recipe.select=agent needs recipe.val_episodes"),
        (["collector.flip_current_v=0"], "contradicts recipe.flip=0.5: set recipe.flip"),
        (["experiment=table1", "recipe.start_frames=100"], "collector.total_frames=100 is smaller"),
        (["experiment=robust", "recipe.val_intensities=[]"], "recipe.val_intensities: give a list of m/s, or null"),
        (["experiment=robust", "recipe.eval_intensities=[]"], "recipe.eval_intensities: give a list"),
        (["experiment=robust", "collector.start_frames=400000"], "collector.start_frames"),
        (["experiment=robust", "recipe.eval_workers=0"], "recipe.eval_workers must be >= 1"),
        (["experiment=robust", "recipe.warm_keep=0"], "recipe.warm_keep must be >= 1 or null"),
        (["recipe.warm_keep=4"], "recipe.warm_keep needs recipe.start_intensity"),
        (["recipe.stage_candidates=false"], "recipe.stage_candidates=false needs recipe.start_intensity"),
        (["experiment=robust", "recipe.select=none", "recipe.stage_candidates=false"],
         "recipe.stage_candidates=false needs recipe.select != none"),
        (["recipe.warm_actor_ema=0.99"], "recipe.warm_actor_ema needs recipe.start_intensity"),
        (["recipe.start_val_episodes=50"], "recipe.start_val_episodes needs recipe.start_intensity"),
        (["+recipe.warm_algo.lr=0.1"], "recipe.warm_algo needs recipe.start_intensity"),
        (["experiment=robust", "+recipe.warm_algo.entropy=0.5"], "recipe.warm_algo: entropy not an algo key"),
        (["experiment=robust", "+recipe.warm_algo.actor_ema=0.99", "recipe.warm_actor_ema=0.999"],
         "recipe.warm_actor_ema and recipe.warm_algo.actor_ema: set one"),
        (["experiment=robust", "+recipe.warm_algo.lr=abc"], "recipe.warm_algo.lr='abc' is no value of algo.lr"),
        (["experiment=robust", "+recipe.warm_algo.actor_ema=1.5"], "algo.actor_ema must be in"),
        (["experiment=robust", "recipe.start_val_episodes=0"], "recipe.start_val_episodes must be >= 1 or null"),
        (["experiment=robust", "recipe.warm_actor_ema=1.5"], "algo.actor_ema must be in"),
    ],
)  # fmt: skip
def test_contradictory_settings_are_named(overrides, message):
    from auv_torchrl.config import compose as compose_cfg

    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)")):
        check_recipe(compose_cfg(overrides))


def test_a_contradiction_in_any_job_of_a_multirun_stops_it_before_anything_is_written(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "auv_torchrl.train", "-m", "experiment=table1", "current.intensity=0.25,0.5",
         "recipe.warm_frames=1000,0", f"hydra.sweep.dir={tmp_path / 'sweep'}"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
    )  # fmt: skip
    assert r.returncode == 2, r.stderr
    assert r.stderr.strip().splitlines() == [
        "auv-train: error: recipe.start_intensity needs recipe.warm_frames >= 1 (each job's own frames)"
    ]
    assert list(tmp_path.iterdir()) == []


def test_a_job_dir_of_another_config_is_refused(tmp_path):
    from auv_torchrl.config import compose as compose_cfg

    claim(tmp_path, compose_cfg(["experiment=smoke"]))
    claim(tmp_path, compose_cfg(["experiment=smoke"]))  # the same job again: fine
    with pytest.raises(ConfigError, match=r"holds a job of another config \(algo.lr differ\)"):
        claim(tmp_path, compose_cfg(["experiment=smoke", "algo.lr=0.01"]))
    run = tmp_path / "run"
    (run / "checkpoints" / "checkpoint-000000000100").mkdir(parents=True)
    with pytest.raises(ConfigError, match=f"continue it with auv-train resume={run}"):
        claim(run, compose_cfg([]))  # a run not started as a job is not taken over


def test_slurm_config_is_documented_yaml_for_submitit():
    path = CONF_DIR / "hydra" / "launcher" / "slurm.yaml"
    text = path.read_text()
    data = yaml.safe_load(text)
    assert data["defaults"] == ["submitit_slurm", "_self_"]
    for key in ("partition", "timeout_min", "cpus_per_task", "gpus_per_node", "mem_gb", "array_parallelism"):
        assert key in data
    assert data["max_num_timeout"] >= 1  # requeued after a time limit: the job resumes from its checkpoint
    assert 'pip install "auv-torchrl[slurm]"' in text
    if importlib.util.find_spec("hydra_plugins.hydra_submitit_launcher") is not None:  # the slurm extra
        assert _compose(["hydra/launcher=slurm"]).hydra.launcher._target_.endswith("SlurmLauncher")
        return
    # without the optional plugin, choosing it names the missing submitit config (no silent fallback)
    with pytest.raises(MissingConfigException, match="submitit_slurm"):
        _compose(["hydra/launcher=slurm"])
