"""auv-eval and the training-time evaluator make the same record of the same episode (policy, seed)."""

import json

import numpy as np
from omegaconf import OmegaConf

from auv_torchrl import make_env
from auv_torchrl.agents import load_policy
from auv_torchrl.agents.policy_io import save_policy
from auv_torchrl.agents.sac import NetSpec, make_actor
from auv_torchrl.config import compose
from auv_torchrl.evaluation import episode_record, evaluate_policy, play_episode
from auv_torchrl.training.evaluator import TrainEvaluator
from auv_torchrl.training.factories import policy_factory

TINY = ["env.camera.size=16", "env.pipeline.length=30", "env.max_steps=40", "current.intensity=0.25"]
EPISODES = 2


def test_training_evaluator_and_auv_eval_record_the_same_episodes(tmp_path):
    cfg = compose(TINY)
    seed = int(cfg.seed) + int(cfg.eval.seed_offset)
    spec = NetSpec(image_size=16)
    actor = make_actor(spec.make())
    path = save_policy(tmp_path / "policy.pt", actor, spec)
    evaluator = TrainEvaluator(
        OmegaConf.to_container(cfg, resolve=True),
        policy_factory(spec),
        seed=seed,
        episodes=EPISODES,
        max_steps=int(cfg.env.max_steps),
        out_dir=tmp_path / "eval",
        intensity={"intensity": 0.25},
    )
    try:
        assert evaluator.trigger(actor, 0)
        trained = evaluator.wait(timeout=300)
        train_records = evaluator.summary.records
    finally:
        evaluator.shutdown()
    env = make_env(TINY)
    try:
        policy = load_policy(path, env)  # what auv-eval policy=checkpoint plays
        records = [episode_record(play_episode(env, policy, seed + k)) for k in range(EPISODES)]
        ref = evaluate_policy(env, policy, EPISODES, seed, record_example=False)
    finally:
        env.close()
    assert len(train_records) == EPISODES
    for mine, theirs in zip(records, train_records, strict=True):
        assert mine.keys() == theirs.keys()
        for key in mine:
            np.testing.assert_array_equal(mine[key], theirs[key], err_msg=key)
    assert trained["per_agent"] == ref["per_agent"] and trained["end_reasons"] == ref["end_reasons"]
    assert json.loads((tmp_path / "eval" / "step_0.json").read_text())["end_reasons"] == ref["end_reasons"]
    assert sum(r["timeout"].sum() + r["lost"].sum() + r["success"].sum() for r in records) > 0
