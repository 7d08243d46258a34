"""Every registered env, parametrized: API conformance, seeding, bad actions, noise."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import s2g_bench
from s2g_bench.envs.oracle import oracle_action
from s2g_bench.errors import ConfigError, InvalidActionError

SMALL = {"resolution": 96, "speech": False}


@pytest.fixture(params=s2g_bench.ALL_ENVS)
def env_id(request):
    return request.param


def test_registered(env_id):
    assert env_id in gym.registry


def test_check_env(env_id):
    env = gym.make(env_id, resolution=96)  # speech on, as by default
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_observation_matches_space(env_id):
    env = gym.make(env_id, **SMALL)
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    assert obs["rgb"].shape == (96, 96, 3) and obs["rgb"].dtype == np.uint8
    assert obs["depth"].dtype == np.float32 and np.isfinite(obs["depth"]).all()
    assert obs["intrinsics"].shape == (3, 3)
    assert info["target"] in info["objects"]
    assert info["target_grasps"].ndim == 2 and info["target_grasps"].shape[1] == 5
    assert info["target_grasps"].shape[0] >= 1
    assert info["target"] in info["object_grasps"]
    assert set(obs) == {"rgb", "depth", "intrinsics", "instruction"}  # speech off
    env.close()


def test_same_seed_same_scene_and_outcome(env_id):
    env = gym.make(env_id, **SMALL)
    outcomes = []
    for _ in range(2):
        obs, info = env.reset(seed=11)
        _, _, _, _, step_info = env.step(oracle_action(info))
        outcomes.append((obs, info, step_info))
    (o1, i1, s1), (o2, i2, s2) = outcomes
    assert np.array_equal(o1["rgb"], o2["rgb"]) and np.array_equal(o1["depth"], o2["depth"])
    assert o1["instruction"] == o2["instruction"]
    assert np.array_equal(i1["target_grasps"], i2["target_grasps"])
    assert (s1["success"], s1["failure_reason"]) == (s2["success"], s2["failure_reason"])
    obs3, _ = env.reset(seed=12)
    assert not np.array_equal(o1["rgb"], obs3["rgb"])
    env.close()


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_action_raises(env_id, bad):
    env = gym.make(env_id, **SMALL)
    env.reset(seed=0)
    with pytest.raises(InvalidActionError, match="NaN or inf"):
        env.step(np.array([10, 10, 0, bad, 5], np.float32))
    with pytest.raises(InvalidActionError, match="shape"):
        env.step(np.zeros(4, np.float32))
    env.close()


def test_rectangle_outside_image_is_a_scored_failure(env_id):
    env = gym.make(env_id, **SMALL)
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(np.array([500, -20, 0, 10, 5], np.float32))
    assert reward == 0.0 and terminated
    assert not info["success"] and info["failure_reason"] == "outside_image"
    env.close()


def test_camera_noise_changes_rgb_only(env_id):
    clean = gym.make(env_id, **SMALL)
    noisy = gym.make(env_id, camera_noise="severe", **SMALL)
    oc, _ = clean.reset(seed=5)
    on, _ = noisy.reset(seed=5)
    assert np.array_equal(oc["depth"], on["depth"])
    diff = np.abs(oc["rgb"].astype(int) - on["rgb"].astype(int))
    assert diff.mean() > 3
    clean.close()
    noisy.close()


def test_bad_kwargs_are_refused(env_id):
    with pytest.raises(ConfigError, match="object_split"):
        gym.make(env_id, object_split="rare")
    with pytest.raises(ConfigError, match="unknown env option"):
        gym.make(env_id, colour="blue")


def test_render_rgb_array(env_id):
    env = gym.make(env_id, render_mode="rgb_array", **SMALL)
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.std() > 5
    env.close()


def test_spoken_instruction_in_observation(env_id):
    env = gym.make(env_id, resolution=64, voices="training")
    obs, info = env.reset(seed=4)
    assert env.observation_space.contains(obs)
    n = int(obs["speech_length"])
    assert 16_000 * 0.5 < n < len(obs["speech"])
    assert np.abs(obs["speech"][:n]).max() > 0.05 and not obs["speech"][n:].any()
    assert info["voice"] == "joe" and info["acoustic_condition"] == "clean"
    again, _ = env.reset(seed=4)
    assert np.array_equal(obs["speech"], again["speech"])
    env.close()


def test_kwargs_round_trip_through_json(env_id):
    import json

    kwargs = {
        "resolution": [80, 64],
        "camera_noise": {"lam": 20.0, "sigma": 0.01},
        "object_split": "unseen",
        "num_objects": [3, 4],
        "speech": False,
        "voices": ["joe"],
        "acoustic_condition": ["clean", "babble"],
    }
    env = gym.make(env_id, **json.loads(json.dumps(kwargs)))
    obs, info = env.reset(seed=0)
    assert obs["rgb"].shape == (64, 80, 3)
    assert 3 <= len(info["objects"]) <= 4
    env.close()
