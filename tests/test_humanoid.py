"""The humanoid, the tabletop scene and the hand IK: names, G1 figures, camera, reach, physics."""

import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from s2g_bench.errors import ConfigError  # noqa: E402
from s2g_bench.sim import humanoid as H  # noqa: E402
from s2g_bench.sim.ik import HandIK, IKResult, top_down_rotation  # noqa: E402

# G1 29-DoF joint ranges, rad (left side; the right mirrors roll and yaw).
G1_RANGES = {
    "waist_yaw_joint": (-2.618, 2.618),
    "waist_roll_joint": (-0.52, 0.52),
    "waist_pitch_joint": (-0.52, 0.52),
    "left_shoulder_pitch_joint": (-3.0892, 2.6704),
    "left_shoulder_roll_joint": (-1.5882, 2.2515),
    "left_shoulder_yaw_joint": (-2.618, 2.618),
    "left_elbow_joint": (-1.0472, 2.0944),
    "left_wrist_roll_joint": (-1.972, 1.972),
    "left_wrist_pitch_joint": (-1.614, 1.614),
    "left_wrist_yaw_joint": (-1.614, 1.614),
}


@pytest.fixture(scope="module")
def scene():
    model = H.load_scene_model()
    data = mujoco.MjData(model)
    H.set_home(model, data)
    return model, data


@pytest.fixture(scope="module")
def ik():
    return HandIK()


def _at_home(model):
    data = mujoco.MjData(model)
    H.set_home(model, data)
    return data


def test_scene_compiles_with_every_name(scene):
    model, _ = scene
    assert model.opt.timestep == pytest.approx(0.002)
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    for arm in H.ARMS:
        for joint in H.WAIST_JOINTS + H.ARM_JOINTS[arm]:
            assert model.joint(joint).type == mujoco.mjtJoint.mjJNT_HINGE
            act = model.actuator(H.actuator_for(joint))
            assert model.actuator_trnid[act.id, 0] == model.joint(joint).id
            np.testing.assert_allclose(act.ctrlrange, model.joint(joint).range)
        for joint in H.FINGER_JOINTS[arm]:
            assert model.joint(joint).type == mujoco.mjtJoint.mjJNT_SLIDE
        grip = model.actuator(H.GRIPPER_ACTUATOR[arm])
        np.testing.assert_allclose(grip.ctrlrange, [0.0, H.GRIPPER_MAX_OPENING])
        assert -grip.forcerange[0] == pytest.approx(H.GRIPPER_MAX_FORCE)
        model.site(H.GRASP_SITE[arm])
    model.camera(H.HEAD_CAMERA)
    model.camera(H.OVERVIEW_CAMERA)
    assert model.cam_fovy[model.camera(H.HEAD_CAMERA).id] == pytest.approx(H.HEAD_CAMERA_FOVY)
    # Legs are welded: the only joints are waist, arms and fingers.
    assert model.njnt == 3 + 2 * 7 + 2 * 2
    assert model.vis.global_.offwidth >= 640 and model.vis.global_.offheight >= 640
    assert not any(model.light_castshadow)


def test_joint_limits_match_the_g1(scene):
    model, _ = scene
    for joint, (lo, hi) in G1_RANGES.items():
        np.testing.assert_allclose(model.joint(joint).range, [lo, hi], atol=0.01)
        if joint.startswith("left_"):
            right = model.joint("right_" + joint[len("left_") :]).range
            mirrored = [-hi, -lo] if ("roll" in joint or "yaw" in joint) else [lo, hi]
            np.testing.assert_allclose(right, mirrored, atol=0.01)


def test_g1_proportions(scene):
    model, _ = scene
    data = mujoco.MjData(model)  # zero posture: arms down, forearms forward
    mujoco.mj_forward(model, data)

    def anchor(joint):
        return data.xanchor[model.joint(joint).id]

    assert data.body("pelvis").xpos[2] == pytest.approx(0.793, abs=0.01)
    assert 1.25 < data.geom("head").xpos[2] + model.geom("head").size[2] < 1.36
    shoulder = anchor("left_shoulder_pitch_joint") - data.body("pelvis").xpos
    assert shoulder[1] == pytest.approx(0.10, abs=0.01) and shoulder[2] == pytest.approx(
        0.29, abs=0.02
    )
    upper = np.linalg.norm(anchor("left_elbow_joint") - anchor("left_shoulder_pitch_joint"))
    fore = np.linalg.norm(anchor("left_wrist_yaw_joint") - anchor("left_elbow_joint"))
    assert upper == pytest.approx(0.19, abs=0.02) and fore == pytest.approx(0.18, abs=0.02)
    robot = [b for b in range(model.nbody) if model.body(b).name not in ("world", "table")]
    mass = model.body_mass[robot].sum()
    assert 30.0 < mass < 38.0
    # Feet rest on the floor.
    for side in H.ARMS:
        foot = data.body(f"{side}_ankle_roll_link")
        assert 0.0 < foot.xpos[2] < 0.05


def test_hand_geometry_and_collision_classes(scene):
    model, data = scene
    for arm in H.ARMS:
        for pad in H.PAD_GEOMS[arm]:
            geom = model.geom(pad)
            np.testing.assert_allclose(2 * geom.size[[0, 2]], [0.02, 0.04], atol=1e-6)
            assert geom.friction[0] == pytest.approx(1.5) and geom.condim == 4
            assert (geom.contype, geom.conaffinity) == (2, 1) and geom.group == 3
        for body in H.hand_body_ids(model, arm):
            geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body]
            assert any(model.geom_contype[g] == 2 and model.geom_conaffinity[g] == 1 for g in geoms)
    table = model.geom(H.TABLE_GEOM)
    assert (table.contype, table.conaffinity) == (1, 3) and table.friction[0] == pytest.approx(1.0)
    top = data.geom_xpos[table.id][2] + table.size[2]
    assert top == pytest.approx(H.TABLE_HEIGHT, abs=1e-6)
    # Robot geoms never collide with each other: contype 2 meets conaffinity 1 only.
    robot = [g for g in range(model.ngeom) if model.geom_contype[g] == 2]
    assert all(model.geom_conaffinity[g] & 2 == 0 for g in robot)


def test_gripper_opening_and_site_frame(scene):
    model, _ = scene
    data = _at_home(model)
    for arm in H.ARMS:
        a, b = (data.geom(p) for p in H.PAD_GEOMS[arm])
        site = data.site(H.GRASP_SITE[arm])
        frame = site.xmat.reshape(3, 3)
        gap = np.dot(a.xpos - b.xpos, frame[:, 1]) - 2 * model.geom(H.PAD_GEOMS[arm][0]).size[1]
        assert gap == pytest.approx(H.GRIPPER_MAX_OPENING, abs=1e-6)
        np.testing.assert_allclose(site.xpos, (a.xpos + b.xpos) / 2, atol=1e-6)  # centre, mid-pad
        palm = data.body(H.HAND_BODY[arm]).xpos
        assert np.dot(site.xpos - palm, frame[:, 2]) > 0.05  # +z runs from palm to fingertips
        np.testing.assert_allclose(np.cross(frame[:, 1], frame[:, 2]), frame[:, 0], atol=1e-9)
        tip = np.dot(a.xpos - site.xpos, frame[:, 2]) + model.geom(H.PAD_GEOMS[arm][0]).size[2]
        assert tip == pytest.approx(H.FINGERTIP_OFFSET, abs=1e-6)
        hand = model.body(H.HAND_BODY[arm]).id
        (palm,) = [
            g
            for g in range(model.ngeom)
            if model.geom_bodyid[g] == hand and model.geom_group[g] == 3
        ]
        face = np.dot(site.xpos - data.geom_xpos[palm], frame[:, 2]) - model.geom_size[palm][2]
        assert face == pytest.approx(H.PALM_OFFSET, abs=1e-6)


def _project(data, cam_id, fovy_deg, points, size=224):
    """Pixel (u, v) of world points in a size x size image, from the camera pose and fovy."""
    pos, rot = data.cam_xpos[cam_id], data.cam_xmat[cam_id].reshape(3, 3)
    local = (points - pos) @ rot  # camera frame: x right, y up, looking along -z
    depth = -local[:, 2]
    f = size / 2 / np.tan(np.deg2rad(fovy_deg) / 2)
    return np.stack(
        [size / 2 + f * local[:, 0] / depth, size / 2 - f * local[:, 1] / depth], 1
    ), depth


def test_head_camera_sees_the_whole_workspace(scene):
    model, _ = scene
    data = _at_home(model)
    cam = model.camera(H.HEAD_CAMERA).id
    corners = H.WORKSPACE.corners()
    pts = np.array([[x, y, H.TABLE_HEIGHT + h] for x, y in corners for h in (0.0, 0.2)])
    uv, depth = _project(data, cam, model.cam_fovy[cam], pts)
    print(f"\nworkspace corners (table to +0.2 m) in the 224 px image: u {uv[:, 0].min():.1f}.."
          f"{uv[:, 0].max():.1f}, v {uv[:, 1].min():.1f}..{uv[:, 1].max():.1f}")  # fmt: skip
    assert (depth > 0.2).all()
    assert (uv > 2).all() and (uv < 222).all(), uv


def test_head_camera_render_agrees_with_the_projection():
    """Markers on the workspace corners land where the pinhole model puts them; arms stay out."""
    spec = H.load_scene_spec()
    for i, (x, y) in enumerate(H.WORKSPACE.corners()):
        spec.worldbody.add_geom(name=f"marker{i}", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.03, 0, 0],
                                pos=[x, y, H.TABLE_HEIGHT + 0.03], contype=0, conaffinity=0)  # fmt: skip
    model = spec.compile()
    data = _at_home(model)
    renderer = mujoco.Renderer(model, 64, 64)
    renderer.update_scene(data, camera=H.HEAD_CAMERA)
    rgb = renderer.render()
    renderer.enable_segmentation_rendering()
    renderer.update_scene(data, camera=H.HEAD_CAMERA)
    seg = renderer.render()[..., 0]
    renderer.close()
    assert rgb.shape == (64, 64, 3) and rgb.std() > 1.0
    cam = model.camera(H.HEAD_CAMERA).id
    for i, (x, y) in enumerate(H.WORKSPACE.corners()):
        (uv,), _ = _project(
            data, cam, model.cam_fovy[cam], np.array([[x, y, H.TABLE_HEIGHT + 0.03]]), 64
        )
        assert seg[int(uv[1]), int(uv[0])] == model.geom(f"marker{i}").id
    seen = {model.geom_bodyid[g] for g in np.unique(seg) if g >= 0}
    arms = {model.body(n).id for n in ("left_elbow_link", "right_elbow_link")}
    arms |= {b for arm in H.ARMS for b in H.hand_body_ids(model, arm)}
    assert not seen & arms


def test_home_posture_holds_in_physics(scene):
    model, _ = scene
    data = _at_home(model)
    for arm in H.ARMS:
        assert data.ctrl[H.gripper_actuator_id(model, arm)] == pytest.approx(H.GRIPPER_MAX_OPENING)
        np.testing.assert_allclose(
            data.ctrl[H.arm_actuator_ids(model, arm)],
            [H.HOME_POSTURE[j] for j in H.WAIST_JOINTS + H.ARM_JOINTS[arm]],
        )
    before = {arm: data.site(H.GRASP_SITE[arm]).xpos.copy() for arm in H.ARMS}
    mujoco.mj_step(model, data, nstep=250)
    for arm in H.ARMS:
        assert np.linalg.norm(data.site(H.GRASP_SITE[arm]).xpos - before[arm]) < 1e-3
    assert data.ncon == 0  # hands clear of the table at home


def test_ik_reaches_the_workspace_top_down(ik):
    targets = H.top_down_targets()
    solved = sum(ik.solve_top_down(arm, pos, yaw).converged for arm, pos, yaw in targets)
    assert len(targets) == 360 and solved / len(targets) >= 0.95  # speed: world_speed.py


def test_ik_result_is_consistent_and_respects_limits(ik, scene):
    model, _ = scene
    target, rot = np.array([0.40, 0.10, H.TABLE_HEIGHT + 0.05]), top_down_rotation(np.pi / 4)
    r = ik.solve("left", target, rot)
    assert isinstance(r, IKResult) and r.converged and r.joint_names == ik.joint_names("left")
    assert r.q.shape == (10,) and r.pos_error < 0.005 and r.rot_error < 0.05
    # Independent check: forward kinematics of the full scene, joints written by name.
    data = _at_home(model)
    for name, value in r.as_dict().items():
        lo, hi = model.joint(name).range
        assert lo - 1e-6 <= value <= hi + 1e-6
        data.joint(name).qpos[0] = value
    mujoco.mj_kinematics(model, data)
    site = data.site(H.GRASP_SITE["left"])
    assert np.linalg.norm(site.xpos - target) < 0.005
    assert np.arccos(np.clip((np.trace(site.xmat.reshape(3, 3).T @ rot) - 1) / 2, -1, 1)) < 0.05
    # The same solve on the scene model (objects-free) gives the same pose; q_init forms agree.
    r2 = HandIK(model).solve("left", target, rot, q_init=r.as_dict())
    assert r2.converged and np.abs(r2.q - r.q).max() < 0.05
    r3 = ik.solve("left", target, rot, q_init=r.q)
    assert r3.converged and r3.iterations <= 2
    with pytest.raises(ConfigError):
        ik.solve("middle", target, rot)
    with pytest.raises(ConfigError):
        ik.solve("left", target, rot, q_init=np.zeros(3))


def test_ik_path_chains_solutions(ik):
    grasp = np.array([0.36, -0.12, H.TABLE_HEIGHT + 0.03])
    rot = top_down_rotation(0.0)
    path = ik.solve_path(
        "right", [(grasp + [0, 0, 0.10], rot), (grasp, rot), (grasp + [0, 0, 0.10], rot)]
    )
    assert [r.converged for r in path] == [True, True, True]
    assert np.abs(path[1].q - path[0].q).max() < 0.6
    assert np.abs(path[2].q - path[0].q).max() < 0.05  # back to the same pre-grasp posture


def test_physics_tracks_an_ik_solution(ik, scene):
    model, _ = scene
    data = _at_home(model)
    target = np.array([0.38, 0.08, H.TABLE_HEIGHT + 0.12])
    r = ik.solve_top_down("left", target, 0.3)
    assert r.converged
    data.ctrl[H.arm_actuator_ids(model, "left")] = ik.arm_vector(r)
    site = data.site(H.GRASP_SITE["left"])
    mujoco.mj_step(model, data, nstep=250)  # 0.5 s from home, a 0.45 m move
    assert np.linalg.norm(site.xpos - target) < 0.01
    mujoco.mj_step(model, data, nstep=250)
    assert np.linalg.norm(site.xpos - target) < 0.001  # steady state
    # A 10 cm step down settles (within 2 mm) in 0.3 s.
    lower = ik.solve_top_down("left", target - [0, 0, 0.10], 0.3, q_init=r.q)
    data.ctrl[H.arm_actuator_ids(model, "left")] = lower.q
    mujoco.mj_step(model, data, nstep=150)
    assert np.linalg.norm(site.xpos - (target - [0, 0, 0.10])) < 0.002


def test_hand_does_not_sink_into_the_table(ik, scene):
    model, _ = scene
    data = _at_home(model)
    r = ik.solve_top_down("left", np.array([0.36, 0.10, H.TABLE_HEIGHT - 0.01]), 0.0)
    data.ctrl[H.arm_actuator_ids(model, "left")] = r.q  # pushes the fingertips 3 cm into the top
    table, deepest = model.geom(H.TABLE_GEOM).id, 0.0
    for _ in range(300):
        mujoco.mj_step(model, data, nstep=2)
        for c in data.contact[: data.ncon]:
            if table in (c.geom1, c.geom2):
                deepest = min(deepest, c.dist)
    assert deepest > -0.005


def _smooth_move(model, data, act, q_end, seconds):
    q_start = data.ctrl[act].copy()
    n = int(seconds / model.opt.timestep / 5)
    for i in range(1, n + 1):
        s = i / n
        data.ctrl[act] = q_start + s * s * (3 - 2 * s) * (q_end - q_start)
        mujoco.mj_step(model, data, nstep=5)


def test_gripper_holds_a_half_kilo_box(ik):
    spec = H.load_scene_spec()
    centre = np.array([0.38, 0.08, H.TABLE_HEIGHT + 0.025])
    body = spec.worldbody.add_body(name="box", pos=centre)
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.025] * 3, mass=0.5, contype=1,
                  conaffinity=3)  # fmt: skip
    model = spec.compile()
    data = _at_home(model)
    rot = top_down_rotation(0.0)
    path = ik.solve_path(
        "left", [(centre + [0, 0, 0.12], rot), (centre, rot), (centre + [0, 0, 0.10], rot)]
    )
    assert all(r.converged for r in path)
    act, grip = H.arm_actuator_ids(model, "left"), H.gripper_actuator_id(model, "left")
    box, site = data.body("box"), data.site(H.GRASP_SITE["left"])

    def in_hand():
        return site.xmat.reshape(3, 3).T @ (box.xpos - site.xpos)

    _smooth_move(model, data, act, path[0].q, 0.8)
    _smooth_move(model, data, act, path[1].q, 0.6)
    mujoco.mj_step(model, data, nstep=150)
    data.ctrl[grip] = 0.0
    mujoco.mj_step(model, data, nstep=250)
    squeeze = -data.actuator_force[grip]
    assert 20.0 <= squeeze <= 40.0
    grasped, z0 = in_hand(), box.xpos[2]
    _smooth_move(model, data, act, path[2].q, 0.6)
    mujoco.mj_step(model, data, nstep=500)  # hold 1 s
    slip = np.linalg.norm(in_hand() - grasped)
    print(f"\nbox hold: squeeze {squeeze:.1f} N, lifted {1e3 * (box.xpos[2] - z0):.1f} mm, "
          f"slip {1e3 * slip:.2f} mm")  # fmt: skip
    assert box.xpos[2] - z0 > 0.08
    assert slip < 0.005


def test_physics_speed(scene):
    model, _ = scene
    data = _at_home(model)
    mujoco.mj_step(model, data, nstep=100)
    t0 = time.perf_counter()
    mujoco.mj_step(model, data, nstep=5000)
    rate = 5000 / (time.perf_counter() - t0)
    print(f"\nphysics: {rate:,.0f} steps/s (empty table, home posture)")
    assert rate > 5000


def test_workspace_validation():
    assert H.WORKSPACE.contains(*H.WORKSPACE.center)
    assert not H.WORKSPACE.contains(H.WORKSPACE.x[1] + 0.01, 0.0)
    (x0, x1), (y0, y1) = H.WORKSPACE.x, H.WORKSPACE.y
    assert x1 - x0 >= 0.20 - 1e-9 and y1 - y0 >= 0.40 - 1e-9
    with pytest.raises(ConfigError):
        H.Workspace(x=(0.5, 0.3), y=(-0.1, 0.1))
    assert H.arm_for(0.1) == "left" and H.arm_for(-0.1) == "right"
    with pytest.raises(ConfigError):
        H.actuator_for("left_elbow")
