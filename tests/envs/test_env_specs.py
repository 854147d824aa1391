"""AUVPipelineEnv: specs, keys, determinism, overview render, camera backends."""

import numpy as np
import pytest
import torch
from torchrl.envs import check_env_specs

from auv_torchrl import make_env as top_make_env
from auv_torchrl.envs import INFO_KEYS, make_env

SMALL = ["env.camera.size=16", "current=uniform", "current.intensity=0.5"]


@pytest.fixture(scope="module")
def env():
    e = make_env(SMALL, seed=0)
    yield e
    e.close()


def test_check_env_specs(env):
    check_env_specs(env, seed=0)


def test_keys_shapes_and_reset_info(env):
    td = env.reset()
    n = 3
    assert td["agents", "observation", "pixels"].shape == (n, 3, 16, 16)
    assert td["agents", "observation", "pixels"].dtype == torch.uint8
    for k in ("current", "position", "pose"):
        assert (
            td["agents", "observation", k].shape == (n, 3)
            and td["agents", "observation", k].dtype == torch.float32
        )
    for k in (
        "success",
        "collision",
        "vertical_error",
        "lateral_error",
        "progress",
        "pipe_in_view",
        "path_heading",
    ):
        assert k in INFO_KEYS
        assert td["agents", "info", k].shape == (n, 1)
    assert td["agents", "alive"].all() and not td["agents", "done"].any() and not td["done"].any()
    assert env.action_spec["agents", "action"].shape == (n, 6)
    out = env.rand_step(td)
    assert out["next", "agents", "reward"].shape == (n, 1)
    assert out["next", "agents", "observation", "pixels"].float().std() > 0


def test_step_output_needs_no_completion_by_envbase(env):
    # AUVPipelineEnv skips EnvBase._step_proc_data: on its output the base version must change nothing
    from torchrl.envs import EnvBase

    td = env.reset()
    for _ in range(3):
        td.set(("agents", "action"), env.action_spec.rand()["agents", "action"])
        out = env._step(td)
        ref = EnvBase._step_proc_data(env, out.clone())
        assert set(ref.keys(True, True)) == set(out.keys(True, True))
        for key in ref.keys(True, True):
            assert ref[key].shape == out[key].shape and ref[key].dtype == out[key].dtype, key
            assert torch.equal(ref[key], out[key]), key
        assert set(env.full_done_spec.keys(True, True)) <= set(out.keys(True, True))
        td = out


def test_pixels_are_the_composer_images_channel_first(env):
    td = env.reset()
    raw = env._ts.observation["pixels"]
    np.testing.assert_array_equal(td["agents", "observation", "pixels"].numpy(), raw.transpose(0, 3, 1, 2))
    np.testing.assert_allclose(
        td["agents", "observation", "position"].numpy(), env._ts.observation["position"], rtol=1e-6
    )


def test_rollout_ends_when_every_auv_is_done():
    e = make_env(
        ["env.camera.size=8", "current=uniform", "current.intensity=1.0", "env.max_steps=80"], seed=2
    )
    r = e.rollout(200, break_when_any_done=True)
    e.close()
    done = r["next", "agents", "done"][..., 0]  # [T, N]
    assert r["next", "done"][-1].item() and done[-1].all()
    assert not r["next", "done"][:-1].any()
    alive = r["next", "agents", "alive"][..., 0]
    assert torch.equal(alive, ~done)  # alive at the next observation <=> not done
    # once done, an agent stays done, gets 0 and keeps its data
    for i in range(3):
        t = int(done[:, i].float().argmax())
        assert done[t:, i].all()
        assert (r["next", "agents", "reward"][t + 1 :, i] == 0).all()
        pos = r["next", "agents", "observation", "position"][t:, i]
        assert (pos == pos[0]).all()


def test_same_seed_same_rollout_bit_for_bit():
    def run(seed):
        e = make_env(["env.camera.size=16"], seed=seed)  # default current: the packaged ROMS file
        torch.manual_seed(0)
        r = e.rollout(25, break_when_any_done=False)
        e.close()
        return r

    a, b, c = run(11), run(11), run(12)
    assert (a == b).all()
    assert not torch.equal(a["agents", "observation", "position"], c["agents", "observation", "position"])


def test_set_seed_replays_an_episode(env):
    env.set_seed(5)
    torch.manual_seed(1)
    a = env.rollout(10, break_when_any_done=False)
    env.set_seed(5)
    torch.manual_seed(1)
    b = env.rollout(10, break_when_any_done=False)
    assert (a == b).all()


def test_top_level_make_env_and_overview():
    e = top_make_env(["env.camera.size=8", "current=none", "env.n_agents=2", "env.offsets=[-2.0,2.0]"])
    td = e.reset()
    assert td["agents", "observation", "pixels"].shape == (2, 3, 8, 8)
    img = e.render_overview()
    assert img.shape == (240, 320, 3) and img.dtype == np.uint8 and img.std() > 5
    assert e.render_overview(height=60, width=80).shape == (60, 80, 3)
    e.close()


def test_raycast_backend_gives_the_same_keys():
    e = make_env(["env.camera.size=8", "current=none", "env.camera.backend=raycast"])
    td = e.rand_step(e.reset())
    pix = td["next", "agents", "observation", "pixels"]
    assert pix.shape == (3, 3, 8, 8) and pix.dtype == torch.uint8 and pix.float().std() > 0
    e.close()


@pytest.mark.parametrize("n,offsets", [(1, "[0.0]"), (4, "[-6.0,-2.0,2.0,6.0]")])
def test_other_formation_sizes(n, offsets):
    e = make_env(["env.camera.size=8", "current=none", f"env.n_agents={n}", f"env.offsets={offsets}"], seed=0)
    check_env_specs(e, seed=0)
    r = e.rollout(3)
    pix = r["next", "agents", "observation", "pixels"]
    assert pix.shape == (3, n, 3, 8, 8)
    assert (pix.float().std(dim=(0, 2, 3, 4)) > 0).all()  # every camera sees something (4th: no floor patch)
    e.close()
