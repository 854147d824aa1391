"""Camera benchmark for `auv-bench`: ms per image, tuned OpenGL vs ray-cast, side by side in one run.

Also holds a small self-contained seabed scene (plane, capsule-chain pipe, AUVs with down-pitched cameras)
used by the benchmark and the camera tests.
"""

from __future__ import annotations

import os
import time

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import mujoco  # noqa: E402

from auv_torchrl.sim.camera.raycast import RaycastCamera  # noqa: E402
from auv_torchrl.sim.camera.render import raycast_options  # noqa: E402

PIPE_PREFIX = "pipe_"


def demo_scene_xml(
    n_segments: int = 40,
    length: float = 100.0,
    diameter: float = 0.5,
    pitch_deg: float = 60.0,
    fovy: float = 90.0,
    n_auvs: int = 3,
    mount: bool = False,
) -> str:
    """MJCF: textured seabed z=0, a gently bending capsule pipe along +x, `n_auvs` mocap AUVs `auv{i}` with
    hull geoms and a camera `cam{i}` at the nose, looking forward and pitched down by `pitch_deg`.
    `mount` adds a geom `mount{i}` of the AUV's own body that sits in its camera's view."""
    r = diameter / 2.0
    xs = np.linspace(-length / 2, length / 2, n_segments + 1)
    ys = 4.0 * np.sin(2 * np.pi * (xs - xs[0]) / length)
    pipe = "\n".join(
        f'<geom name="{PIPE_PREFIX}{i}" type="capsule" size="{r}" rgba="0.85 0.55 0.15 1" '
        f'fromto="{xs[i]:.4f} {ys[i]:.4f} {r} {xs[i + 1]:.4f} {ys[i + 1]:.4f} {r}"/>'
        for i in range(n_segments)
    )
    p = np.deg2rad(pitch_deg)
    cam_axes = f"0 -1 0 {np.sin(p):.6f} 0 {np.cos(p):.6f}"  # x right (-y body), y up tilted forward
    auvs = "\n".join(
        f'<body name="auv{i}" mocap="true" pos="{-40 + 3 * i} {3 * (i - 1)} 2">'
        f'<geom name="hull{i}" type="capsule" size="0.125" fromto="-0.8 0 0 0.8 0 0" rgba="0.9 0.9 0.2 1"/>'
        f'<geom name="fin{i}" type="box" size="0.1 0.01 0.15" pos="-0.7 0 0.15" rgba="0.2 0.2 0.2 1"/>'
        + (
            f'<geom name="mount{i}" type="box" size="0.3 0.3 0.03" pos="1.6 0 -0.7" rgba="1 0 0 1"/>'
            if mount
            else ""
        )
        + f'<camera name="cam{i}" pos="0.95 0 0" xyaxes="{cam_axes}" fovy="{fovy}"/></body>'
        for i in range(n_auvs)
    )
    return f"""<mujoco model="raycast_demo">
  <visual><quality shadowsize="0" numslices="12" numstacks="6"/><global offwidth="64" offheight="64"/>
    <map znear="0.001"/></visual>
  <asset>
    <texture name="sand" type="2d" builtin="checker" width="64" height="64" rgb1="0.55 0.5 0.35"
             rgb2="0.45 0.42 0.3"/>
    <material name="seabed" texture="sand" texrepeat="20 20"/>
  </asset>
  <worldbody>
    <light directional="true" dir="0.2 0.3 -1" diffuse="0.8 0.8 0.8" castshadow="false"/>
    <geom name="seabed" type="plane" size="200 200 0.1" material="seabed"/>
    <geom name="rock" type="box" size="0.6 0.5 0.4" pos="10 -6 0.4" rgba="0.4 0.4 0.45 1"/>
    <geom name="boulder" type="sphere" size="0.7" pos="-20 6 0.3" rgba="0.35 0.3 0.3 1"/>
    <geom name="post" type="cylinder" size="0.2 1" pos="25 -3 1" rgba="0.6 0.6 0.6 1"/>
    {pipe}
    {auvs}
  </worldbody>
</mujoco>"""


def pipe_geom_ids(model: mujoco.MjModel) -> np.ndarray:
    ids = [g for g in range(model.ngeom) if (model.geom(g).name or "").startswith(PIPE_PREFIX)]
    return np.asarray(ids, dtype=np.int32)


def pipe_point(x: float, length: float = 100.0) -> tuple[np.ndarray, float]:
    """Centre-line point (on the seabed) and heading of the demo pipe at abscissa x."""
    y = 4.0 * np.sin(2 * np.pi * (x + length / 2) / length)
    dy = 4.0 * 2 * np.pi / length * np.cos(2 * np.pi * (x + length / 2) / length)
    return np.array([x, y, 0.0]), float(np.arctan2(dy, 1.0))


def random_poses(rng: np.random.Generator, n: int, length: float = 100.0):
    """`n` (pos, quat) AUV poses near the pipe: lateral +-2.5 m, 1.5..4 m up, heading +-35 deg off the pipe,
    roll/pitch +-10 deg — the range a following policy visits."""
    poses = []
    for _ in range(n):
        x = rng.uniform(-0.4 * length, 0.4 * length)
        c, heading = pipe_point(x, length)
        lat = rng.uniform(-2.5, 2.5)
        pos = c + lat * np.array([-np.sin(heading), np.cos(heading), 0.0]) + [0, 0, rng.uniform(1.5, 4.0)]
        yaw = heading + np.deg2rad(rng.uniform(-35, 35))
        roll, pitch = np.deg2rad(rng.uniform(-10, 10, size=2))
        quat = np.empty(4)
        mujoco.mju_euler2Quat(quat, np.array([roll, pitch, yaw]), "xyz")
        poses.append((pos, quat))
    return poses


def tune_opengl(model: mujoco.MjModel, size: int) -> None:
    """The house OpenGL tuning: off-screen buffer sized to the camera, no shadows, low geometry quality."""
    model.vis.global_.offwidth = size
    model.vis.global_.offheight = size
    model.vis.quality.shadowsize = 0
    model.vis.quality.numslices = 8
    model.vis.quality.numstacks = 4
    model.vis.quality.numquads = 1
    model.vis.quality.offsamples = 0


def opengl_renderer(model: mujoco.MjModel, height: int, width: int | None = None) -> mujoco.Renderer:
    """mujoco.Renderer with shadows, reflections and skybox off (call `tune_opengl` on the model first)."""
    renderer = mujoco.Renderer(model, height, width or height)
    for flag in (
        mujoco.mjtRndFlag.mjRND_SHADOW,
        mujoco.mjtRndFlag.mjRND_REFLECTION,
        mujoco.mjtRndFlag.mjRND_SKYBOX,
    ):
        renderer.scene.flags[flag] = 0
    return renderer


def _task_env(size: int, backend: str, seed: int):
    """The composer env inside `auv_torchrl.envs.make_env`'s env (no current), and that env."""
    from auv_torchrl.envs import make_env

    env = make_env(["current=none", f"env.camera.size={size}", f"env.camera.backend={backend}"], seed=seed)
    return env.composer_env, env


def _actions(rng: np.random.Generator, n: int, steps: int) -> np.ndarray:
    """Mostly "front", sometimes a side or vertical move: poses a following policy visits."""
    act = np.full((steps, n), 4)
    odd = rng.random((steps, n)) < 0.3
    act[odd] = rng.integers(0, 4, size=odd.sum())
    return act


def _bench_task(size: int, n_poses: int, reps: int, seed: int) -> dict:
    env_gl, rl_gl = _task_env(size, "opengl", seed)
    env_ray, rl_ray = _task_env(size, "raycast", seed)
    cam_cfg = rl_gl.env_cfg.camera
    try:
        n = rl_gl.n_agents
        acts = _actions(np.random.default_rng(seed), n, n_poses)
        # per image: the task's own OpenGL cameras vs RaycastCameras built as the task builds them
        env_gl.reset()
        physics, task = env_gl.physics, env_gl.task
        model, data = physics.model.ptr, physics.data.ptr
        bodies = [physics.bind(a.body).element_id for a in task.auvs]
        opts = raycast_options(cam_cfg)  # the task's look, as its raycast backend builds them
        rays = [
            RaycastCamera(model, c, size, cam_cfg.fovy, b, **opts)
            for c, b in zip(task.camera_names, bodies, strict=True)
        ]
        for cam in rays:
            cam.render(data)  # compiles (or loads) the kernels outside the timing
        out = np.zeros((n, size, size, 3), np.uint8)
        every = np.ones(n, dtype=bool)
        # the poses, as MuJoCo states: each backend then renders all of them in turn, twice (GL, ray, GL,
        # ray), so that neither is timed on caches the other has just filled (llvmpipe's are large)
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        states = []
        for a in acts:
            if env_gl.step(a).last():
                env_gl.reset()
            states.append(np.empty(mujoco.mj_stateSize(model, spec)))
            mujoco.mj_getState(model, data, states[-1], spec)
        t_gl = t_ray = t_cast = 0.0
        for _ in range(2):
            for state in states:
                mujoco.mj_setState(model, data, state, spec)
                mujoco.mj_forward(model, data)
                task.render_cameras(physics, out, every)  # warm
                t0 = time.perf_counter()
                for _ in range(reps):
                    task.render_cameras(physics, out, every)
                t_gl += time.perf_counter() - t0
            for state in states:
                mujoco.mj_setState(model, data, state, spec)
                mujoco.mj_forward(model, data)
                t0 = time.perf_counter()
                for _ in range(reps):
                    for cam in rays:
                        cam.render(data)
                t1 = time.perf_counter()
                for _ in range(reps):
                    for cam in rays:
                        cam.cast(data)
                t_ray, t_cast = t_ray + t1 - t0, t_cast + time.perf_counter() - t1
        images = 2 * n_poses * reps * n
        # per env step (3 AUVs, physics + cameras), the two backends stepped alternately with the same actions
        s_gl = s_ray = 0.0
        env_gl.reset()
        env_ray.reset()
        for a in _actions(np.random.default_rng(seed + 1), n, 4 * n_poses):
            t0 = time.perf_counter()
            done_gl = env_gl.step(a).last()
            t1 = time.perf_counter()
            done_ray = env_ray.step(a).last()
            t2 = time.perf_counter()
            s_gl, s_ray = s_gl + t1 - t0, s_ray + t2 - t1
            if done_gl:
                env_gl.reset()
            if done_ray:
                env_ray.reset()
        steps = 4 * n_poses
        return {
            "scene": f"task: {model.ngeom} geoms, {model.nbody} bodies, {n} AUVs",
            "images": images,
            "opengl_ms_per_image": 1e3 * t_gl / images,
            "raycast_ms_per_image": 1e3 * t_ray / images,
            "raycast_cast_ms_per_image": 1e3 * t_cast / images,
            "env_step_ms_opengl": 1e3 * s_gl / steps,
            "env_step_ms_raycast": 1e3 * s_ray / steps,
        }
    finally:
        for env, rl in ((env_gl, rl_gl), (env_ray, rl_ray)):
            rl.close()  # the task's cameras
            env.close()


def _bench_demo(size: int, n_poses: int, reps: int, seed: int) -> dict:
    model = mujoco.MjModel.from_xml_string(demo_scene_xml())
    tune_opengl(model, size)
    data = mujoco.MjData(model)
    renderer = opengl_renderer(model, size)
    ray = RaycastCamera(
        model, "cam0", size, exclude_body_id=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "auv0")
    )
    ray.render(data)  # compiles (or loads) the kernels outside the timing
    t_gl = t_ray = t_cast = 0.0
    try:
        for pos, quat in random_poses(np.random.default_rng(seed), n_poses):
            data.mocap_pos[0], data.mocap_quat[0] = pos, quat
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera="cam0")
            renderer.render()  # warm
            t0 = time.perf_counter()
            for _ in range(reps):
                renderer.update_scene(data, camera="cam0")
                renderer.render()
            t1 = time.perf_counter()
            for _ in range(reps):
                ray.render(data)
            t2 = time.perf_counter()
            for _ in range(reps):
                ray.cast(data)
            t3 = time.perf_counter()
            t_gl, t_ray, t_cast = t_gl + t1 - t0, t_ray + t2 - t1, t_cast + t3 - t2
    finally:
        renderer.close()
    images = n_poses * reps
    return {
        "scene": f"demo: {model.ngeom} geoms, {model.nbody} bodies",
        "images": images,
        "opengl_ms_per_image": 1e3 * t_gl / images,
        "raycast_ms_per_image": 1e3 * t_ray / images,
        "raycast_cast_ms_per_image": 1e3 * t_cast / images,
    }


def bench_camera(
    size: int = 32, n_poses: int = 30, reps: int = 10, seed: int = 0, scene: str = "task"
) -> dict:
    """Milliseconds per `size`x`size` image, OpenGL vs ray-cast, measured pose by pose in one run.

    scene="task": the composer PipelineTask (3 AUVs, capsule-chain pipe): the task's own tuned OpenGL
    cameras vs RaycastCamera, plus ms per env step with each backend. scene="demo": the self-contained scene.
    """
    if scene not in ("task", "demo"):
        raise ValueError(f"bench_camera: scene must be 'task' or 'demo', got {scene!r}")
    res = (_bench_task if scene == "task" else _bench_demo)(size, n_poses, reps, seed)
    res = {k: round(v, 4) if isinstance(v, float) else v for k, v in res.items()}
    res["speedup_raycast_vs_opengl"] = round(res["opengl_ms_per_image"] / res["raycast_ms_per_image"], 2)
    if "env_step_ms_opengl" in res:
        res["env_step_speedup"] = round(res["env_step_ms_opengl"] / res["env_step_ms_raycast"], 2)
    env = {"mujoco_gl": os.environ.get("MUJOCO_GL"), "lp_num_threads": os.environ.get("LP_NUM_THREADS")}
    return {"size": size, **env, **res}


if __name__ == "__main__":
    import argparse
    import json

    p = argparse.ArgumentParser(description=bench_camera.__doc__.splitlines()[0])
    p.add_argument("--size", type=int, default=32)
    p.add_argument("--scene", choices=("task", "demo"), default="task")
    p.add_argument("--poses", type=int, default=30)
    p.add_argument("--reps", type=int, default=10)
    args = p.parse_args()
    print(json.dumps(bench_camera(args.size, args.poses, args.reps, scene=args.scene), indent=2))
