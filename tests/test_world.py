"""The world: layouts, settling, ground truth, grasp execution and scoring in physics."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import s2g_bench  # noqa: F401
from s2g_bench.envs.oracle import oracle_action
from s2g_bench.sim import humanoid
from s2g_bench.sim.grasp_pose import grasp_from_rectangle
from s2g_bench.sim.layout import Region, sample_layout
from s2g_bench.sim.objects import categories


def _penetration(model, data, a_body: int, b_body: int) -> float:
    worst = 0.0
    for i in range(data.ncon):
        c = data.contact[i]
        bodies = {model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2]}
        if bodies == {a_body, b_body}:
            worst = min(worst, c.dist)
    return -worst


@pytest.mark.parametrize("seed", range(4))
def test_six_object_layouts_do_not_interpenetrate(seed):
    rng = np.random.default_rng(seed)
    ws = humanoid.WORKSPACE
    table = Region((0.18, 0.58), (-0.3, 0.3))
    layout = sample_layout(
        rng, categories("all"), 6, Region(ws.x, ws.y), table, humanoid.TABLE_HEIGHT
    )
    assert len({o.category for o in layout.objects}) == 6
    spec = humanoid.load_scene_spec()
    from s2g_bench.sim.objects import add_to_spec

    for o in layout.objects:
        add_to_spec(spec, o.instance, o.name, o.position, o.yaw)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, o.name) for o in layout.objects]
    for i, a in enumerate(ids):
        for b in ids[i + 1 :]:
            assert _penetration(model, data, a, b) < 1e-3


def test_objects_settle_visible_and_at_rest():
    env = gym.make("S2G-SingleObject-v0", speech=False, num_objects=6, resolution=112)
    _, info = env.reset(seed=2)
    world = env.unwrapped.world
    assert len(info["objects"]) == 6
    mask = world.object_mask()
    for i in range(6):
        assert (mask == i).sum() >= 10, f"object {info['objects'][i]} not visible"
    speeds = [np.linalg.norm(world.data.cvel[b][3:]) for b in world.object_bodies.values()]
    assert max(speeds) < 0.05  # m/s: settled before the first observation
    env.close()


def test_ground_truth_rectangles_lie_on_the_target():
    env = gym.make("S2G-SingleObject-v0", speech=False, num_objects=4)
    for seed in range(3):
        obs, info = env.reset(seed=seed)
        base = env.unwrapped
        mask = base.world.object_mask()
        index = info["objects"].index(info["target"])
        for rect in info["target_grasps"][: info["target_grasps_count"]]:
            u, v = np.rint(rect[:2]).astype(int)
            assert mask[v, u] == index
            grasp = grasp_from_rectangle(
                rect,
                obs["depth"],
                base.world.camera(),
                humanoid.TABLE_HEIGHT,
                humanoid.GRIPPER_MAX_OPENING,
            )
            target = base.world.object_position(base.targets[0])
            assert np.linalg.norm(grasp.surface[:2] - target[:2]) < 0.15
            assert 0.02 < grasp.opening <= humanoid.GRIPPER_MAX_OPENING
    env.close()


def test_oracle_grasps_and_lifts_the_target():
    env = gym.make("S2G-SingleObject-v0", speech=False, num_objects=3)
    successes = 0
    for seed in range(6):
        _, info = env.reset(seed=seed)
        _, reward, terminated, _, info = env.step(oracle_action(info))
        assert terminated
        if info["success"]:
            successes += 1
            assert info["grasped_object"] == info["target"] and reward == 1.0
        else:
            assert info["failure_reason"] in {
                "missed",
                "dropped",
                "wrong_object",
                "ik_not_converged",
                "unreachable",
            }
    assert successes >= 4
    env.close()


def test_grasping_empty_table_misses():
    env = gym.make("S2G-SingleObject-v0", speech=False, num_objects=1)
    obs, info = env.reset(seed=0)
    base = env.unwrapped
    # A rectangle on a bare patch of table, far from the only object.
    mask = base.world.object_mask()
    target_px = info["target_grasps"][0][:2]
    rows, cols = np.nonzero(mask < 0)
    far = np.argmax(
        (cols - target_px[0]) ** 2
        + (rows - target_px[1]) ** 2
        - 1e6 * (obs["depth"][rows, cols] > 1.2)
    )
    action = np.array([cols[far], rows[far], 0.0, 20.0, 8.0], np.float32)
    _, _, _, _, info = env.step(action)
    assert not info["success"]
    assert info["failure_reason"] in {"missed", "unreachable", "ik_not_converged"}
    env.close()


def test_multi_object_episode_takes_targets_off_the_table():
    env = gym.make("S2G-MultiObject-v0", speech=False)
    _, info = env.reset(seed=1)
    assert 2 <= len(info["targets"]) <= 3
    assert " then the " in env.unwrapped.instruction
    first = env.unwrapped.targets[0]
    _, _, terminated, _, info = env.step(oracle_action(info))
    if info["success"]:
        assert env.unwrapped.world.object_position(first)[2] < 0.5  # parked on the floor
        assert not terminated and info["target_index"] == 1
        assert info["per_target"][0]["success"]
    else:
        assert terminated and not info["episode_success"]
    env.close()
