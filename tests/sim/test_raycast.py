"""Ray-cast camera: agreement with MuJoCo's OpenGL renderer, own-body exclusion, water optics, noise."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from auv_torchrl.bench.camera import (  # noqa: E402
    bench_camera,
    demo_scene_xml,
    opengl_renderer,
    pipe_geom_ids,
    random_poses,
    tune_opengl,
)
from auv_torchrl.errors import ConfigError  # noqa: E402
from auv_torchrl.sim.camera.raycast import RaycastCamera  # noqa: E402
from auv_torchrl.sim.camera.raycast_shading import geom_colours  # noqa: E402


def _body(model, name):
    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)


def _geom(model, name):
    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)


def _set_pose(model, data, pos, quat):
    data.mocap_pos[0], data.mocap_quat[0] = pos, quat
    mujoco.mj_forward(model, data)


def _opengl_geom_ids(renderer, data, camera):
    renderer.update_scene(data, camera=camera)
    seg = renderer.render()
    ids = seg[..., 0].astype(np.int32)
    ids[seg[..., 1] != int(mujoco.mjtObj.mjOBJ_GEOM)] = -1
    return ids


def _iou(a, b):
    union = np.logical_or(a, b).sum()
    return np.logical_and(a, b).sum() / union if union else 1.0


@pytest.fixture(scope="module")
def scene():
    model = mujoco.MjModel.from_xml_string(demo_scene_xml())
    return model, mujoco.MjData(model)


@pytest.mark.parametrize("size", [32, 64, (24, 40)])
def test_pipe_mask_matches_opengl_over_random_poses(size):
    """What the ray-cast camera sees agrees with OpenGL segmentation: pipe IoU >= 0.8 at every pose."""
    model = mujoco.MjModel.from_xml_string(demo_scene_xml())
    data = mujoco.MjData(model)
    h, w = (size, size) if isinstance(size, int) else size
    tune_opengl(model, max(h, w))  # the tuned renderer the env uses: 8-slice capsules, no shadows
    renderer = opengl_renderer(model, h, w)
    renderer.enable_segmentation_rendering()
    cam = RaycastCamera(model, "cam0", (h, w), exclude_body_id=_body(model, "auv0"))
    pipe = pipe_geom_ids(model)
    seen, ious, agree = 0, [], []
    try:
        for pos, quat in random_poses(np.random.default_rng(7), 40):
            _set_pose(model, data, pos, quat)
            gl = _opengl_geom_ids(renderer, data, "cam0")
            ray = cam.cast(data).copy()
            assert ray.shape == gl.shape == (h, w)
            agree.append(np.mean((ray == gl) | (np.isin(ray, pipe) & np.isin(gl, pipe))))
            gl_pipe, ray_pipe = np.isin(gl, pipe), np.isin(ray, pipe)
            if gl_pipe.sum() < 0.01 * h * w:
                continue
            seen += 1
            ious.append(_iou(gl_pipe, ray_pipe))
    finally:
        renderer.close()
    assert seen >= 25, f"the pipe was in view at only {seen} of 40 poses"
    assert min(ious) >= 0.8, f"pipe IoU per pose: {np.round(ious, 3)}"
    # the rest of the scene (seabed, rocks, other AUVs, open water) agrees too
    assert np.mean(agree) >= 0.97, np.round(agree, 3)


def test_own_body_is_excluded():
    model = mujoco.MjModel.from_xml_string(demo_scene_xml(mount=True))
    data = mujoco.MjData(model)
    _set_pose(model, data, np.array([-20.0, 0.0, 3.0]), np.array([1.0, 0, 0, 0]))
    mount = _geom(model, "mount0")
    blind = RaycastCamera(model, "cam0", 32, exclude_body_id=-1).cast(data)
    own = RaycastCamera(model, "cam0", 32, exclude_body_id=_body(model, "auv0")).cast(data)
    assert (blind == mount).sum() > 20  # the mount is in view when nothing is excluded ...
    assert not np.isin(own, [_geom(model, n) for n in ("mount0", "hull0", "fin0")]).any()  # ... and never hit
    assert (own[blind == mount] == _geom(model, "seabed")).all()  # the camera sees past it


def _flat_scene(rgba="0.2 0.6 0.8 1", light_dir="0 0 -1"):
    xml = f"""<mujoco><worldbody><light directional="true" dir="{light_dir}"/>
      <geom name="floor" type="plane" size="50 50 0.1" rgba="{rgba}"/>
      <body name="auv" mocap="true" pos="0 0 3"><camera name="down" fovy="60"/></body></worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def test_clear_water_shows_lit_geom_colour():
    """No attenuation or backscatter, light along the normal: pixels are the geom's rgb (Lambert = 1)."""
    model, data = _flat_scene()
    cam = RaycastCamera(model, "down", 16, attenuation=0.0, backscatter=0.0, ambient=0.2)
    img = cam.render(data)
    expected = np.round(255 * model.geom_rgba[0, :3]).astype(np.uint8)
    assert img.dtype == np.uint8 and img.shape == (16, 16, 3)
    assert np.abs(img.astype(int) - expected).max() <= 1
    # light at 60 deg from the normal: ambient + (1 - ambient) * cos(60 deg)
    model, data = _flat_scene(light_dir=f"{np.sin(np.pi / 3)} 0 {-np.cos(np.pi / 3)}")
    img = RaycastCamera(model, "down", 16, attenuation=0.0, backscatter=0.0, ambient=0.2).render(data)
    expected = np.round(255 * model.geom_rgba[0, :3] * (0.2 + 0.8 * 0.5)).astype(np.uint8)
    assert np.abs(img.astype(int) - expected).max() <= 1


def test_attenuation_fades_red_first_and_far_pixels_turn_to_water():
    model, data = _flat_scene(rgba="0.8 0.8 0.8 1")
    water = np.array([0.05, 0.2, 0.3])
    cam = RaycastCamera(model, "down", 8, attenuation=(0.5, 0.1, 0.08), backscatter=0.1, water_rgb=water)
    means = []
    for height in (1.0, 3.0, 8.0):
        data.mocap_pos[0] = [0, 0, height]
        mujoco.mj_forward(model, data)
        means.append(cam.render(data).reshape(-1, 3).mean(axis=0))
    red_over_blue = [m[0] / m[2] for m in means]
    assert red_over_blue[0] > red_over_blue[1] > red_over_blue[2]
    # the formula itself, at the centre ray (distance = height, Lambert = 1)
    d = 8.0
    centre = (0.8 * np.exp(-np.array([0.5, 0.1, 0.08]) * d) + water * (1 - np.exp(-0.1 * d))) * 255
    assert (
        np.abs(cam.render(data)[4, 4].astype(float) - centre).max() <= 3.0
    )  # pixel centre is ~4 deg off axis
    # a camera looking at open water (no hit) sees exactly the water colour
    data.mocap_quat[0] = [0.0, 1.0, 0.0, 0.0]  # flipped: looking up
    mujoco.mj_forward(model, data)
    img = cam.render(data)
    assert (cam.geom_ids == -1).all() and np.isinf(cam.depth).all()
    assert (img == np.floor(255 * water + 0.5).astype(np.uint8)).all()


def test_lambert_shading_follows_the_surface_normal():
    """A sphere lit from +x and the camera's side: brightness follows the normal's angle to the light."""
    xml = """<mujoco><worldbody><light directional="true" dir="-1 1 0"/>
      <geom name="ball" type="sphere" size="1" rgba="0.9 0.9 0.9 1"/>
      <body name="eye" pos="0 -5 0" xyaxes="1 0 0 0 0 1"><camera name="c" fovy="40"/></body></worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    cam = RaycastCamera(model, "c", 33, attenuation=0.0, backscatter=0.0, ambient=0.1)
    img = cam.render(data).astype(int).sum(axis=2)
    hit = cam.geom_ids == 0
    cols = np.where(hit.any(axis=0))[0]
    assert len(cols) > 10
    assert (
        img[16, cols.max()] > img[16, 16] > img[16, cols.min()]
    )  # +x side brightest, -x side in ambient only


def test_noise_is_seeded_and_off_by_default(scene):
    model, data = scene
    _set_pose(model, data, *random_poses(np.random.default_rng(1), 1)[0])
    auv = _body(model, "auv0")
    clean = RaycastCamera(model, "cam0", 32, exclude_body_id=auv)
    a, b = clean.render(data), clean.render(data)
    assert np.array_equal(a, b)
    into = np.zeros((2, 32, 32, 3), np.uint8)
    assert clean.render(data, out=into[1]) is not None and np.array_equal(into[1], a) and not into[0].any()
    n1 = RaycastCamera(model, "cam0", 32, exclude_body_id=auv, noise_std=0.03, seed=5).render(data)
    n2 = RaycastCamera(model, "cam0", 32, exclude_body_id=auv, noise_std=0.03, seed=5).render(data)
    n3 = RaycastCamera(model, "cam0", 32, exclude_body_id=auv, noise_std=0.03, seed=6).render(data)
    assert np.array_equal(n1, n2) and not np.array_equal(n1, n3)
    diff = n1.astype(float) - a.astype(float)
    assert 3.0 < diff.std() < 12.0  # ~0.03 * 255, a little less where the clip at 0 / 255 bites
    assert abs(diff.mean()) < 1.5


def test_colour_follows_mujoco_material_rule():
    xml = """<mujoco><asset><material name="red" rgba="1 0 0 1"/></asset><worldbody>
      <geom name="by_material" type="sphere" size="1" material="red"/>
      <geom name="own_rgba" type="sphere" size="1" pos="3 0 0" material="red" rgba="0 1 0 1"/>
      <geom name="plain" type="sphere" size="1" pos="6 0 0"/></worldbody></mujoco>"""
    colours = geom_colours(mujoco.MjModel.from_xml_string(xml))
    np.testing.assert_allclose(colours, [[1, 0, 0], [0, 1, 0], [0.5, 0.5, 0.5], [0, 0, 0]])
    # a textured material: its rgba times the texture's mean colour (red/blue checker -> half red, half blue)
    xml = """<mujoco><asset><texture name="c" type="2d" builtin="checker" width="8" height="8" rgb1="1 0 0"
      rgb2="0 0 1"/><material name="m" texture="c" rgba="1 1 0.5 1"/></asset><worldbody>
      <geom type="plane" size="1 1 1" material="m"/></worldbody></mujoco>"""
    np.testing.assert_allclose(
        geom_colours(mujoco.MjModel.from_xml_string(xml))[0], [0.5, 0, 0.25], atol=0.01
    )


def test_bad_settings_raise_config_error(scene):
    model, _ = scene
    with pytest.raises(ConfigError, match="no camera named 'nope'"):
        RaycastCamera(model, "nope", 32)
    with pytest.raises(ConfigError, match="fovy"):
        RaycastCamera(model, "cam0", 32, fovy=180.0)
    with pytest.raises(ConfigError, match="geomgroup"):
        RaycastCamera(model, "cam0", 32, geomgroup=(1, 1, 1))
    with pytest.raises(ConfigError, match="attenuation"):
        RaycastCamera(model, "cam0", 32, attenuation=(0.1, -0.2, 0.1))


def _opengl_image(model, data, camera, fog=False):
    renderer = mujoco.Renderer(model, 64, 64)
    renderer.update_scene(data, camera=camera)
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_FOG] = int(fog)
    img = renderer.render().astype(int)
    renderer.enable_segmentation_rendering()
    ids = _opengl_geom_ids(renderer, data, camera)
    renderer.close()
    return img, ids


_LIT_SCENE = """<mujoco><statistic extent="1" center="0 0 0"/><visual><global offwidth="64" offheight="64"/><quality shadowsize="0"/>
  <headlight ambient="0.2 0.15 0.1" diffuse="0.5 0.5 0.4" specular="0 0 0"/>
  <map fogstart="{fog0}" fogend="{fog1}" znear="0.01"/><rgba fog="0.1 0.3 0.4 1"/></visual>
  <asset><texture name="t" type="2d" file="{png}"/><material name="m" texture="t" texrepeat="0.3 0.7" specular="0"
  rgba="1 0.8 1 1"/><material name="dull" specular="0"/></asset>
  <worldbody><light directional="true" dir="0.3 0 -1" diffuse="0.4 0.3 0.4" specular="0 0 0" castshadow="false"/>
  <geom name="floor" type="plane" size="5 7 0.1" material="m" pos="-1 2 0" euler="0 0 10"/>
  <geom name="ball" type="sphere" size="1" pos="-1 2 1" rgba="0.8 0.3 0.2 1" material="dull"/>
  <camera name="eye" pos="-1 -3 8" xyaxes="1 0 0 0 0.8 0.6" fovy="60"/></worldbody></mujoco>"""


@pytest.fixture()
def lit_scene(tmp_path):
    """A textured plane (an asymmetric gradient texture, repeated 0.3 x 0.7 times, turned 10 deg) and a ball,
    lit by a coloured headlight and a slanted sun; fog from 3 to 12 (in units of the scene's extent)."""
    from PIL import Image

    grad = np.zeros((16, 16, 3), np.uint8)
    grad[..., 0] = 16 * np.arange(16)[None, :]
    grad[..., 1] = 16 * np.arange(16)[:, None]
    grad[..., 2] = 128
    Image.fromarray(grad).save(tmp_path / "grad.png")
    xml = _LIT_SCENE.format(png=tmp_path / "grad.png", fog0=3, fog1=12)
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def test_mujoco_lighting_and_plane_texture_match_opengl(lit_scene):
    """lighting='mujoco' + textures: the headlight and the sun as MuJoCo lights them, the plane's texture
    sampled where MuJoCo maps it; compared with OpenGL pixel by pixel where both see the same geom."""
    model, data = lit_scene
    cam = RaycastCamera(
        model,
        "eye",
        64,
        attenuation=0.0,
        backscatter=0.0,
        lighting="mujoco",
        textures=True,
        water_rgb=(0, 0, 0),
    )
    ray = cam.render(data).astype(int)
    gl, ids = _opengl_image(model, data, "eye")
    for name, limit in (("floor", 12.0), ("ball", 6.0)):
        same = (ids == _geom(model, name)) & (cam.geom_ids == _geom(model, name))
        assert same.sum() > 100
        err = np.abs(ray - gl)[same].mean(axis=0)
        assert err.max() < limit, (name, err)  # OpenGL filters the texture; the ray-cast samples texels
    # the texture really is sampled: the mean colour instead is far off on the floor
    flat = RaycastCamera(
        model, "eye", 64, attenuation=0.0, backscatter=0.0, lighting="mujoco", water_rgb=(0, 0, 0)
    )
    same = (ids == _geom(model, "floor")) & (flat.cast(data) == _geom(model, "floor"))
    assert np.abs(flat.render(data).astype(int) - gl)[same].mean() > 15.0


def test_fog_matches_opengl_linear_fog(lit_scene):
    """fog=(start, end): OpenGL's linear fog on eye depth towards the water colour; a miss is water."""
    model, data = lit_scene
    water = model.vis.rgba.fog[:3]
    fog = (model.vis.map.fogstart, model.vis.map.fogend)
    extent = model.stat.extent  # 1: OpenGL's fog distances are in units of it
    cam = RaycastCamera(
        model,
        "eye",
        64,
        lighting="mujoco",
        textures=True,
        water_rgb=water,
        fog=(fog[0] * extent, fog[1] * extent),
    )
    ray = cam.render(data).astype(int)
    gl, ids = _opengl_image(model, data, "eye", fog=True)
    same = (ids == cam.geom_ids) & (ids >= 0)
    assert same.sum() > 1000
    assert np.abs(ray - gl)[same].mean(axis=0).max() < 8.0
    clear, _ = _opengl_image(model, data, "eye", fog=False)
    # the fog changes this view far more than the ray-cast differs from OpenGL
    assert np.abs(clear - gl)[same].mean() > 2 * np.abs(ray - gl)[same].mean()
    miss = cam.geom_ids < 0
    assert miss.any() and (ray[miss] == np.floor(255 * water + 0.5)).all()
    assert cam.max_distance == pytest.approx(fog[1] * extent / cam._eye_depth.min())
    with pytest.raises(ConfigError, match="fog"):
        RaycastCamera(model, "eye", 8, fog=(5.0, 5.0))
    with pytest.raises(ConfigError, match="lighting"):
        RaycastCamera(model, "eye", 8, lighting="phong")
    spot = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><light pos="0 0 5" dir="0 0 -1"/><camera name="c" pos="0 0 3"/></worldbody></mujoco>'
    )
    with pytest.raises(ConfigError, match="directional lights only"):
        RaycastCamera(spot, "c", 8, lighting="mujoco")


def test_task_raycast_images_look_like_the_task_opengl_images():
    """The task's ray-cast cameras (env.camera.water=fog) render what its OpenGL cameras render, to a few grey
    levels: same lights, the sand checker in phase with OpenGL's floor patches, the same fog."""
    from auv_torchrl.sim.camera.render import raycast_options

    size = 32
    env, cfg = _task_env([f"env.camera.size={size}"])
    try:
        env.reset()
        physics, task = env.physics, env.task
        model, data = physics.model.ptr, physics.data.ptr
        opts = raycast_options(cfg.env.camera)
        cam = RaycastCamera(model, task.camera_names[0], size, cfg.env.camera.fovy, _auv_body(env, 0), **opts)
        rng = np.random.default_rng(5)
        out = np.zeros((cfg.env.n_agents, size, size, 3), np.uint8)
        first = np.zeros(cfg.env.n_agents, bool)
        first[0] = True
        errs = []
        for _ in range(30):
            _place_near_track(env, cfg, rng)
            task.render_cameras(physics, out, first)
            errs.append(np.abs(out[0].astype(int) - cam.render(data).astype(int)))
    finally:
        env.task.close()
        env.close()
    err = np.stack(errs)
    assert err.reshape(-1, 3).mean(axis=0).max() < 3.0, err.reshape(-1, 3).mean(axis=0)
    assert (err.max(axis=-1) <= 8).mean() > 0.95  # the rest: the pipe's tessellated edges


def test_bench_camera_reports_both_backends():
    tune_model = mujoco.MjModel.from_xml_string(demo_scene_xml())
    tune_opengl(tune_model, 32)
    assert tune_model.vis.global_.offwidth == 32 and tune_model.vis.quality.shadowsize == 0
    for scene in ("demo", "task"):
        res = bench_camera(size=16, n_poses=2, reps=1, scene=scene)
        assert res["size"] == 16 and res["images"] >= 2
        assert res["opengl_ms_per_image"] > 0 and res["raycast_ms_per_image"] > 0
        assert res["speedup_raycast_vs_opengl"] == pytest.approx(
            res["opengl_ms_per_image"] / res["raycast_ms_per_image"], rel=0.01
        )
    assert res["env_step_ms_opengl"] > 0 and res["env_step_ms_raycast"] > 0
    with pytest.raises(ValueError, match="scene"):
        bench_camera(scene="gpu")


def test_flat_copy_only_on_the_mujoco_versions_it_was_tested_on():
    from auv_torchrl.sim.camera.raycast_scene import flat_copy_works

    assert flat_copy_works("3.2.0") and flat_copy_works("4.2.0") and flat_copy_works(mujoco.__version__)
    assert not flat_copy_works("4.3.0") and not flat_copy_works("4.10.1") and not flat_copy_works("5.0.0")


def test_flat_scene_hits_equal_mj_multiray_on_the_full_model(scene):
    """The private one-body copy (speed) returns the same geoms, distances and normals as the full model."""
    model, data = scene
    auv = _body(model, "auv0")
    flat = RaycastCamera(model, "cam0", 32, exclude_body_id=auv)
    full = RaycastCamera(model, "cam0", 32, exclude_body_id=auv, flatten=False)
    assert flat.flat is not None and full.flat is None
    poses = random_poses(np.random.default_rng(3), 10)
    poses.append((np.array([48.0, -5.0, 3.0]), np.array([1.0, 0, 0, 0])))  # far from every geom's origin
    for pos, quat in poses:
        _set_pose(model, data, pos, quat)
        data.mocap_pos[1] = pos + [4.0, 0.0, -0.5]  # another AUV right ahead, in view
        mujoco.mj_forward(model, data)
        a, b = flat.cast(data).copy(), full.cast(data).copy()
        np.testing.assert_array_equal(a, b)
        np.testing.assert_allclose(flat.depth, full.depth, rtol=1e-12)
        np.testing.assert_array_equal(flat.render(data), full.render(data))
    assert (a == _geom(model, "seabed")).any()  # the last, far pose still sees the seabed
    data.mocap_pos[1] = [-37.0, 0.0, 2.0]


def test_closed_form_planes_equal_mj_multiray():
    """Planes are met in closed form (no mj_multiRay): finite half-sizes, a tilted plane and the back face
    (MuJoCo's planes are one-sided) give the same hits as mj_multiRay on the full model, from above, from
    below and from beside a box standing on the floor."""
    xml = """<mujoco><worldbody>
      <geom name="floor" type="plane" size="6 4 0.1" rgba="0.6 0.5 0.3 1"/>
      <geom name="ramp" type="plane" size="2 2 0.1" pos="3 0 1" euler="0 30 0" rgba="0.2 0.6 0.2 1"/>
      <geom name="post" type="box" size="0.3 0.3 1" pos="-2 1 1" rgba="0.9 0.1 0.1 1"/>
      <body name="cam" mocap="true" pos="0 0 5"><camera name="c" fovy="100"/></body>
    </worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    closed = RaycastCamera(model, "c", 24)
    full = RaycastCamera(model, "c", 24, flatten=False)
    assert closed.flat is not None and list(closed._planes) == [_geom(model, "floor"), _geom(model, "ramp")]
    seen = set()
    for pos, euler in [((0, 0, 5), (0, 0, 0)), ((0, 0, -3), (180, 0, 0)), ((-6, 3, 1.5), (70, 0, -120)),
                       ((5, -2, 3), (40, 20, 60)), ((0, 0, 0.5), (90, 0, 0))]:  # fmt: skip
        quat = np.empty(4)
        mujoco.mju_euler2Quat(quat, np.deg2rad(euler), "xyz")
        data.mocap_pos[0], data.mocap_quat[0] = pos, quat
        mujoco.mj_forward(model, data)
        a, b = closed.cast(data).copy(), full.cast(data).copy()
        np.testing.assert_array_equal(a, b)
        np.testing.assert_allclose(closed.depth, full.depth, rtol=1e-12)
        np.testing.assert_array_equal(closed.render(data), full.render(data))
        seen |= set(np.unique(a).tolist())
    # every surface and open water (past the finite floor, and the floor's back from below) were in view
    assert seen == {-1, _geom(model, "floor"), _geom(model, "ramp"), _geom(model, "post")}


def test_a_directional_light_on_a_moving_body_follows_it_in_both_lightings():
    """A directional light carried by a moving body is read at every render, with MuJoCo's lights and with
    Lambert: turning the body from lighting the floor head-on to grazing it darkens the floor."""
    xml = """<mujoco><visual><headlight active="0" ambient="0 0 0"/></visual><worldbody>
      <geom name="floor" type="plane" size="0 0 0.1" rgba="0.8 0.8 0.8 1"/>
      <body name="lamp" mocap="true" pos="0 0 4"><light directional="true" dir="0 0 -1" diffuse="1 1 1"/></body>
      <camera name="c" pos="0 0 3" fovy="60"/>
    </worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    for lighting in ("mujoco", "lambert"):
        cam = RaycastCamera(model, "c", 8, lighting=lighting, attenuation=0.0, backscatter=0.0)
        mean = []
        for quat in ([1.0, 0, 0, 0], [np.cos(0.6), np.sin(0.6), 0, 0]):  # straight down, then 69 deg off
            data.mocap_quat[0] = quat
            mujoco.mj_forward(model, data)
            mean.append(cam.render(data).astype(float).mean())
        assert mean[1] < 0.6 * mean[0], (lighting, mean)


# ---- the real task (auv_torchrl.sim) ----------------------------------------------------------------


def _task_env(overrides=()):
    from auv_torchrl.config import compose
    from auv_torchrl.ocean import make_current_field
    from auv_torchrl.sim import episode_duration, make_composer_env, operating_box

    cfg = compose(["current=none", *overrides])
    field = make_current_field(cfg.current, box=operating_box(cfg.env), duration_s=episode_duration(cfg.env))
    return make_composer_env(cfg.env, field, seed=0), cfg


def _place_auv(env, i, pos, yaw, roll=0.0, pitch=0.0):
    physics = env.physics
    joint = physics.model.body_jntadr[physics.model.body_parentid[_auv_body(env, i)]]
    adr = physics.model.jnt_qposadr[joint]
    quat = np.empty(4)
    mujoco.mju_euler2Quat(quat, np.array([roll, pitch, yaw]), "xyz")
    physics.data.qpos[adr : adr + 7] = [*pos, *quat]
    physics.forward()


def _place_near_track(env, cfg, rng):
    """AUV1 at a random pose around its own track (offset -3 m; its camera is aimed at the pipe from there):
    +-2.5 m lateral, 1-4 m above the pipe, heading +-35 deg off the route, roll and pitch +-10 deg."""
    route = env.task.route
    s = rng.uniform(0.0, route.length)
    xy = route.offset_point(s, cfg.env.offsets[0] + rng.uniform(-2.5, 2.5))
    z = cfg.env.pipeline.diameter + rng.uniform(1.0, 4.0)
    yaw = float(route.heading_at(s)) + np.radians(rng.uniform(-35, 35))
    roll, pitch = np.radians(rng.uniform(-10, 10, size=2))
    _place_auv(env, 0, [*xy, z], yaw, roll, pitch)


def _auv_body(env, i):
    return env.physics.bind(env.task.auvs[i].body).element_id


@pytest.mark.parametrize("size", [32, 64])
def test_real_task_pipe_mask_matches_opengl(size):
    """In the composer task, at random AUV poses around the route: pipe IoU >= 0.8 vs the task's OpenGL."""
    env, cfg = _task_env([f"env.camera.size={size}"])
    try:
        env.reset()
        physics, task = env.physics, env.task
        model, data = physics.model.ptr, physics.data.ptr
        pipe = np.array([g for g in range(model.ngeom) if model.geom(g).name.startswith("pipeline/pipe")])
        assert len(pipe) >= 10
        # the reference is OpenGL segmentation with the true round pipe: the task's speed tuning draws
        # capsules as octagons (numslices 8, up to 7.6% thinner), which the aimed camera's oblique view of a
        # thin far pipe turns into whole pixels of disagreement
        q = model.vis.quality
        low = (q.numslices, q.numstacks)
        q.numslices, q.numstacks = 32, 16
        renderer = mujoco.Renderer(model, size, size)  # buffer as the task set it
        q.numslices, q.numstacks = low
        renderer.enable_segmentation_rendering()
        cam = RaycastCamera(model, task.camera_names[0], size, cfg.env.camera.fovy, _auv_body(env, 0))
        full = RaycastCamera(
            model, task.camera_names[0], size, cfg.env.camera.fovy, _auv_body(env, 0), flatten=False
        )
        rng = np.random.default_rng(11)
        ious = []
        for _ in range(30):
            _place_near_track(env, cfg, rng)
            gl = _opengl_geom_ids(renderer, data, task.camera_names[0])
            ray = cam.cast(data)
            np.testing.assert_array_equal(ray, full.cast(data))  # culled flat copy == the full model
            gl_pipe, ray_pipe = np.isin(gl, pipe), np.isin(ray, pipe)
            if gl_pipe.sum() >= 0.01 * size * size:
                ious.append(_iou(gl_pipe, ray_pipe))
        renderer.close()
    finally:
        env.task.close()
        env.close()
    assert len(ious) >= 20, f"pipe in view at only {len(ious)} of 30 poses"
    assert min(ious) >= 0.8, np.round(ious, 3)


def test_task_renders_pixels_with_the_raycast_backend():
    from auv_torchrl.sim.camera.render import raycast_options

    env, cfg = _task_env(["env.camera.backend=raycast", "env.camera.size=32"])
    try:
        ts = env.reset()
        pix = ts.observation["pixels"]
        assert pix.dtype == np.uint8 and pix.shape == (cfg.env.n_agents, 32, 32, 3)
        for _ in range(3):
            ts = env.step(np.full(cfg.env.n_agents, 4))
        pix = ts.observation["pixels"]
        # each AUV's image is its own camera's ray-cast render at this state, with the pipe in it
        physics, task = env.physics, env.task
        model = physics.model.ptr
        pipe = [g for g in range(model.ngeom) if model.geom(g).name.startswith("pipeline/pipe")]
        for i, name in enumerate(task.camera_names):
            opts = raycast_options(cfg.env.camera)
            cam = RaycastCamera(model, name, 32, cfg.env.camera.fovy, _auv_body(env, i), **opts)
            np.testing.assert_array_equal(pix[i], cam.render(physics.data.ptr))
            assert np.isin(cam.geom_ids, pipe).sum() > 20
    finally:
        env.task.close()
        env.close()
