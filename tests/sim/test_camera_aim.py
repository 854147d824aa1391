"""env.camera.aim_at_pipe: the outer AUVs' cameras roll towards the pipe, so on track it is well inside the
image (measured on the real task with the ray-cast camera's per-pixel geom ids; same pose as OpenGL's)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from auv_torchrl.sim.camera.raycast import RaycastCamera  # noqa: E402


def _pipe_columns(aim: bool, size: int = 32):
    """Per AUV at reset (on track, standoff 2 m): (pipe pixel fraction, mean |column - centre| / half)."""
    from auv_torchrl.config import compose
    from auv_torchrl.ocean import make_current_field
    from auv_torchrl.sim import episode_duration, make_composer_env, operating_box

    cfg = compose(["current=none", f"env.camera.size={size}", f"env.camera.aim_at_pipe={str(aim).lower()}"])
    field = make_current_field(cfg.current, box=operating_box(cfg.env), duration_s=episode_duration(cfg.env))
    env = make_composer_env(cfg.env, field, seed=0)
    try:
        env.reset()
        model, data = env.physics.model.ptr, env.physics.data.ptr
        pipe = [g for g in range(model.ngeom) if model.geom(g).name.startswith("pipeline/pipe")]
        out = []
        for i, name in enumerate(env.task.camera_names):
            body = env.physics.bind(env.task.auvs[i].body).element_id
            ids = RaycastCamera(model, name, size, cfg.env.camera.fovy, body).cast(data)
            mask = np.isin(ids.reshape(size, size), pipe)
            cols = np.nonzero(mask)[1]
            off = np.abs(cols - (size - 1) / 2).mean() / (size / 2) if len(cols) else 1.0
            out.append((mask.mean(), off))
        return out, cfg.env.offsets
    finally:
        env.task.close()
        env.close()


@pytest.mark.parametrize("size", [32])
def test_aimed_cameras_put_the_pipe_inside_the_frame(size):
    aimed, offsets = _pipe_columns(True, size)
    plain, _ = _pipe_columns(False, size)
    for i, off in enumerate(offsets):
        assert aimed[i][0] > 0.01, f"AUV{i + 1}: pipe in {aimed[i][0]:.1%} of the aimed image"
        if off == 0:
            assert aimed[i] == pytest.approx(plain[i])  # the centre camera is not rolled
        else:
            # unaimed, the outer AUVs see the pipe near the image's edge; aimed, nearer the centre
            assert aimed[i][1] < plain[i][1] - 0.3, (i, aimed[i], plain[i])
            assert aimed[i][1] < 0.3, (i, aimed[i])
