"""Every registered env, parametrized: API conformance, seeding, actions, settings, lifecycle."""

import json
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.registration import EnvSpec
from gymnasium.utils.env_checker import check_env

import s2g_bench
from s2g_bench.envs.actions import NO_GRASP
from s2g_bench.envs.base import MAX_TARGET_GRASPS, RENDER_SIZE, TabletopGraspEnv
from s2g_bench.envs.lifecycle import EnvClosedError, ResetNeededError
from s2g_bench.envs.oracle import oracle_action
from s2g_bench.errors import ConfigError, InvalidActionError, S2GError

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


def test_docstring_has_gymnasium_sections(env_id):
    doc = type(gym.make(env_id, **SMALL).unwrapped).__doc__ or ""
    for section in (
        "Description",
        "Action Space",
        "Observation Space",
        "Rewards",
        "Starting State / Randomizations",
        "Episode End",
        "Info",
        "Arguments",
        "Version History",
    ):
        assert f"## {section}\n" in doc, section


def test_observation_matches_space(env_id):
    env = gym.make(env_id, **SMALL)
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    assert obs["rgb"].shape == (96, 96, 3) and obs["rgb"].dtype == np.uint8
    assert obs["depth"].dtype == np.float32 and np.isfinite(obs["depth"]).all()
    assert obs["intrinsics"].shape == (3, 3)
    assert info["target"] in info["objects"]
    assert info["target"] in info["object_grasps"]
    assert set(obs) == {"rgb", "depth", "intrinsics", "instruction"}  # speech off
    env.close()


def test_target_grasps_are_padded_with_a_count(env_id):
    env = gym.make(env_id, **SMALL)
    _, info = env.reset(seed=3)
    rects, k = info["target_grasps"], info["target_grasps_count"]
    assert rects.shape == (MAX_TARGET_GRASPS, 5) and rects.dtype == np.float32
    assert 1 <= k <= MAX_TARGET_GRASPS and len(info["target_grasp_parts"]) == k
    assert (rects[:k, 3] > 0).all() and not rects[k:].any()
    own, _ = info["object_grasps"][info["target"]]  # the same rectangles, unpadded
    assert np.array_equal(rects[:k], own)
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


def test_action_space_is_what_a_rectangle_can_be(env_id):
    space = gym.make(env_id, resolution=[80, 64], speech=False).action_space
    assert space.shape == (5,) and space.dtype == np.float32
    np.testing.assert_allclose(space.low, [-80, -64, -np.pi, 1e-3, 1e-3], rtol=1e-6)
    np.testing.assert_allclose(space.high, [159, 127, np.pi, 160, 160], rtol=1e-6)


def _bad_actions(w):
    """(action, message) pairs that ``step`` must refuse, for a w x w image."""
    return [
        (np.array([10, 10, 0, np.nan, 5], np.float32), "NaN or inf"),
        (np.array([10, 10, 0, np.inf, 5]), "NaN or inf"),
        ([10, 10, None, 10, 5], "dtype object"),
        (np.zeros(4, np.float32), "shape"),
        (np.zeros((1, 5), np.float32), "shape"),
        (3.0, "shape"),
        (np.array([10, 10, 0, 1e300, 5]), "width 1e\\+300 not in"),
        (np.array([10, 10, 0, 0, 5]), "width 0 not in"),
        (np.array([10, 10, 0, -5, 5]), "width -5 not in"),
        (np.array([10, 10, 0, 10, 0]), "height 0 not in"),
        (np.array([10, 10, 0, 2 * w + 1, 5]), "width .* not in"),
        (np.array([10, 10, 4.0, 10, 5]), "angle 4 not in"),
        (np.array([1e6, 10, 0, 10, 5]), "cx 1e\\+06 not in"),
        (np.array([10, -2 * w, 0, 10, 5]), "cy .* not in"),
        (np.array(["10", "10", "0", "10", "5"]), "dtype <U2"),
        (np.ones(5, bool), "dtype bool"),
        ([True, 10, 0, 10, 5], "a bool"),
        (np.ones(5, complex), "dtype complex128"),
        ([[1, 2], 3, 4, 5, 6], "must be a \\(5,\\) array"),
    ]


def test_invalid_actions_raise_before_any_physics(env_id, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes MUJOCO_LOG.TXT here on a bad control
    env = gym.make(env_id, **SMALL)
    _, info = env.reset(seed=0)
    base = env.unwrapped
    for action, message in _bad_actions(96):
        with pytest.raises(InvalidActionError, match=message):
            env.step(action)
        assert base.step_index == 0 and base.results == []  # nothing was executed
    _, _, _, _, info = env.step(oracle_action(info))  # the episode is still usable
    assert isinstance(info["success"], bool | np.bool_)
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    env.close()


def test_edge_of_the_action_space_gives_no_numpy_warning(env_id, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    env = gym.make(env_id, **SMALL)
    low, high = env.action_space.low, env.action_space.high
    edges = [
        [0, 0, high[2], high[3], high[4]],
        [95, 95, low[2], high[3], low[4]],
        [47.5, 47.5, 0.7, low[3], low[4]],
        [0, 95, 1.2, high[3], high[4]],
    ]
    for action in edges:
        env.reset(seed=0)
        assert env.action_space.contains(np.array(action, np.float32))
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            env.step(np.array(action, np.float32))
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    env.close()


def test_rectangle_outside_image_is_a_scored_failure(env_id):
    env = gym.make(env_id, **SMALL)
    for action in ([150, -20, 0, 10, 5], NO_GRASP):
        env.reset(seed=0)
        assert env.action_space.contains(np.asarray(action, np.float32))
        _, reward, terminated, _, info = env.step(np.asarray(action, np.float32))
        assert reward == 0.0 and terminated
        assert not info["success"] and info["failure_reason"] == "outside_image"
    env.close()


def test_step_after_the_episode_ended_raises(env_id):
    env = gym.make(env_id, **SMALL)
    env.reset(seed=0)
    _, _, terminated, _, _ = env.step(NO_GRASP)  # a failed step ends both envs' episodes
    assert terminated
    for _ in range(2):
        with pytest.raises(ResetNeededError, match="after the episode ended.*call reset"):
            env.step(NO_GRASP)
    assert issubclass(ResetNeededError, gym.error.ResetNeeded)
    _, info = env.reset(seed=0)  # reset starts a new episode
    _, _, terminated, _, _ = env.step(oracle_action(info))
    env.close()


def test_raw_env_lifecycle_errors_say_what_to_call(env_id):
    base = gym.make(env_id, render_mode="rgb_array", **SMALL).unwrapped
    assert isinstance(base, TabletopGraspEnv)
    with pytest.raises(ResetNeededError, match=r"render\(\) called before reset\(\)"):
        base.render()
    with pytest.raises(ResetNeededError, match=r"step\(\) called before reset\(\); call reset"):
        base.step(NO_GRASP)
    base.close()
    base.close()  # twice is fine
    for call in (base.reset, lambda: base.step(NO_GRASP), base.render):
        with pytest.raises(EnvClosedError, match=r"after close\(\); make a new env"):
            call()
    assert issubclass(EnvClosedError, S2GError)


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


BAD_KWARGS = [
    ({"object_split": "rare"}, "object_split must be one of"),
    ({"colour": "blue"}, "unknown env option"),
    ({"settle_time": -0.1}, r"settle_time must be a number of seconds in \[0, 10\], got -0.1"),
    ({"settle_time": float("nan")}, "settle_time .* got nan"),
    ({"settle_time": "0.3"}, "settle_time .* got '0.3'"),
    ({"hold_time": -1}, r"hold_time must be .* \[0, 10\], got -1"),
    ({"lift_threshold": 0.0}, r"lift_threshold must be a number of metres in \(0, 0.14\]"),
    ({"lift_threshold": "high"}, "lift_threshold .* got 'high'"),
    ({"camera_noise": {"lam": 1e20, "sigma": 0.01}}, r"camera_noise lam .* \(0, 1e\+06\]"),
    ({"camera_noise": {"lam": "20", "sigma": 0.01}}, "camera_noise lam .* got '20'"),
    ({"camera_noise": {"lam": 20}}, "exactly 'lam' and 'sigma'"),
    ({"camera_noise": "loud"}, "camera_noise must be one of"),
    ({"num_objects": [1.5, 3.7]}, "num_objects must be an integer or"),
    ({"num_objects": True}, "num_objects must be an integer or"),
    ({"num_objects": [4, 3]}, "1 <= min <= max <= 8"),
    ({"num_objects": 9}, "1 <= min <= max <= 8"),
    ({"speech": "no"}, "speech must be true or false, got 'no'"),
    ({"resolution": [64.5, 64]}, "resolution must be 16-1024 pixels"),
    ({"resolution": 8}, "resolution must be 16-1024 pixels"),
    ({"resolution": "96"}, "resolution must be an integer or"),
    ({"acoustic_condition": ""}, "acoustic_condition must be one of"),
    ({"acoustic_condition": []}, "acoustic_condition must be one of"),
    ({"acoustic_condition": ["clean", "attic"]}, "acoustic_condition must be one of"),
    ({"max_speech_seconds": -1}, r"max_speech_seconds must be .* \[1, 60\], got -1"),
    ({"phrasing": "poetic"}, "phrasing must be one of"),
    ({"voices": []}, "voices must be a name"),
    ({"voices": "nobody"}, "voices='nobody': unknown voice"),
    ({"render_mode": "depth"}, "render_mode must be None or 'rgb_array'"),
]


@pytest.mark.parametrize(("kwargs", "message"), BAD_KWARGS, ids=lambda x: str(x)[:30])
def test_bad_kwargs_are_refused_where_given(env_id, kwargs, message):
    with pytest.raises(ConfigError, match=message):
        gym.make(env_id, **kwargs)


def test_multi_object_env_needs_three_objects():
    with pytest.raises(ConfigError, match="num_objects must be at least 3 for MultiObjectEnv"):
        gym.make("S2G-MultiObject-v0", num_objects=1, speech=False)
    with pytest.raises(ConfigError, match="at least 3"):
        gym.make("S2G-MultiObject-v0", num_objects=[2, 6], speech=False)


def test_render_rgb_array_is_the_third_person_view(env_id):
    env = gym.make(env_id, render_mode="rgb_array", **SMALL)
    env.reset(seed=0)
    frame = env.render()
    width, height = RENDER_SIZE
    assert frame.shape == (height, width, 3) == (360, 480, 3) and frame.dtype == np.uint8
    assert frame.std() > 5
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


def test_kwargs_round_trip_through_json_and_the_spec(env_id):
    kwargs = {
        "resolution": [80, 64],
        "camera_noise": {"lam": 20.0, "sigma": 0.01},
        "object_split": "unseen",
        "num_objects": [3, 4],
        "speech": False,
        "voices": ["joe"],
        "acoustic_condition": ["clean", "babble"],
        "settle_time": 0.3,
    }
    env = gym.make(env_id, **json.loads(json.dumps(kwargs)))
    obs, info = env.reset(seed=0)
    assert obs["rgb"].shape == (64, 80, 3)
    assert 3 <= len(info["objects"]) <= 4
    json.dumps(env.spec.kwargs)  # JSON-serializable
    again = gym.make(env.spec.id, **env.spec.kwargs)
    from_json = gym.make(EnvSpec.from_json(env.spec.to_json()))
    for other in (again, from_json):
        assert other.unwrapped.config == env.unwrapped.config
        assert other.spec.kwargs == env.spec.kwargs
        obs2, _ = other.reset(seed=0)
        assert np.array_equal(obs["rgb"], obs2["rgb"])
        other.close()
    env.close()


def _grasp_of(info: dict, category: str) -> np.ndarray:
    """The ground-truth oracle's rectangle for any object on the table, by category."""
    rects, parts = info["object_grasps"][category]
    return oracle_action({"target_grasps": rects, "target_grasp_parts": parts, "target_part": ""})


def test_multi_object_order_any_counts_a_named_object_out_of_order():
    """The second target grasped first: ``strict`` scores ``wrong_object`` and ends the episode,
    ``any`` counts it and asks for the first; a non-named object is a failed attempt."""
    assert gym.make("S2G-MultiObject-v0", **SMALL).unwrapped.order == "strict"  # v0's rule
    for seed in range(20):
        runs = {}
        for order in ("strict", "any"):
            env = gym.make("S2G-MultiObject-v0", order=order, **SMALL)
            _, info = env.reset(seed=seed)
            second = info["targets"][1]
            runs[order] = (env, info, *env.step(_grasp_of(info, second))[1:])
        env, info, reward, terminated, _, after = runs["any"]
        if reward == 1.0:
            break
        for env, *_ in runs.values():
            env.close()
    else:
        pytest.fail("the oracle never held a second target first in 20 seeds")
    assert after["success"] and not terminated and after["held"] == [second]
    assert after["target"] == second  # the step's result names what it held
    assert after["target_index"] == 0 and not after["episode_success_strict"]  # next: the first
    others = [c for c in after["objects"] if c not in after["targets"]]
    if others and after["object_grasps"][others[0]][0].shape[0]:
        _, reward, terminated, _, miss = env.step(_grasp_of(after, others[0]))
        assert reward == 0.0 and not miss["success"] and not terminated
    env_strict, _, reward, terminated, _, after = runs["strict"]
    assert reward == 0.0 and terminated and after["failure_reason"] == "wrong_object"
    assert not after["episode_success"] and after["held"] == []
    env.close()
    env_strict.close()


def test_multi_object_order_any_is_bounded_and_strict_is_its_prefix():
    env = gym.make("S2G-MultiObject-v0", order="any", **SMALL)
    assert env.spec.max_episode_steps == 5  # a guard: never at an episode's last step
    _, info = env.reset(seed=2)
    n = len(info["targets"])
    for k in range(n + 1):  # every attempt misses: one per target, plus one
        _, reward, terminated, truncated, info = env.step(NO_GRASP)
        assert reward == 0.0 and terminated == (k == n) and not truncated
    assert info["max_attempts"] == n + 1 and not info["episode_success"]
    with pytest.raises(ResetNeededError):
        env.step(NO_GRASP)
    strict = gym.make("S2G-MultiObject-v0", **SMALL)
    for seed in range(3):  # the oracle in spoken order: the same observations under both rules
        (oa, ia), (os_, is_) = env.reset(seed=seed), strict.reset(seed=seed)
        done = False
        while not done:
            assert np.array_equal(oa["rgb"], os_["rgb"]) and ia["target"] == is_["target"]
            oa, _, done, _, ia = env.step(oracle_action(ia))
            os_, _, done_s, _, is_ = strict.step(oracle_action(is_))
            assert (ia["success"], ia["held"]) == (is_["success"], is_["held"])
            if not ia["success"]:
                break
        assert ia["episode_success_strict"] == is_["episode_success_strict"]
        assert is_["episode_success"] == is_["episode_success_strict"]
    env.close()
    strict.close()


def test_multi_object_kwargs_order_and_num_targets():
    for seed in range(4):
        env = gym.make("S2G-MultiObject-v0", num_targets=2, **SMALL)
        assert len(env.reset(seed=seed)[1]["targets"]) == 2
        env.close()
    default = gym.make("S2G-MultiObject-v0", **SMALL)
    explicit = gym.make("S2G-MultiObject-v0", num_targets=[2, 3], order="strict", **SMALL)
    assert default.reset(seed=9)[1]["targets"] == explicit.reset(seed=9)[1]["targets"]
    assert explicit.spec.kwargs["order"] == "strict"
    default.close()
    explicit.close()
    for kwargs, message in (
        ({"order": "sorted"}, "order must be one of"),
        ({"num_targets": 4}, r"num_targets must be .* 2 <= min <= max <= 3"),
        ({"num_targets": [3, 2]}, "num_targets must be"),
    ):
        with pytest.raises(ConfigError, match=message):
            gym.make("S2G-MultiObject-v0", **kwargs, **SMALL)
    with pytest.raises(ConfigError, match="unknown env option"):
        gym.make("S2G-SingleObject-v0", order="any", **SMALL)
