"""Hypothesis over what users hand the envs: kwargs and actions.

Every generated kwargs dict either makes an env that resets as documented or raises the
project's :class:`~s2g_bench.errors.ConfigError`; every generated action either steps (a scored
attempt, reward 0 or 1) or raises :class:`~s2g_bench.errors.InvalidActionError`, and an action
outside the declared Box never succeeds. The "ci" profile (conftest.py) runs ~25 examples a
test; ``--hypothesis-profile thorough`` runs 500.
"""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from s2g_bench.envs.registration import ALL_ENVS  # noqa: E402
from s2g_bench.errors import ConfigError, InvalidActionError, S2GError  # noqa: E402

SHARED = settings(suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])

JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.lists(st.integers(-3, 12), max_size=3),
    st.lists(st.floats(allow_nan=True), max_size=3),
    st.dictionaries(st.sampled_from(["lam", "sigma", "x"]), st.floats(-1e21, 1e21), max_size=3),
)
GOOD = {
    "resolution": st.sampled_from([32, 48, [48, 32]]),
    "camera_noise": st.sampled_from(["none", "mild", "severe", {"lam": 30.0, "sigma": 0.01}]),
    "object_split": st.sampled_from(["seen", "unseen", "all"]),
    "num_objects": st.sampled_from([3, [3, 4], [4, 6]]),
    "settle_time": st.floats(0.0, 1.0),
    "hold_time": st.floats(0.0, 1.0),
    "lift_threshold": st.floats(0.01, 0.1),
    "speech": st.just(False),
    "acoustic_condition": st.sampled_from(["clean", "babble", ["clean", "stationary"]]),
    "phrasing": st.sampled_from(["train", "heldout"]),
    "max_speech_seconds": st.floats(1.0, 20.0),
}


@st.composite
def env_kwargs(draw):
    """Kwargs whose every key is usually valid, and one or two of which are junk."""
    keys = draw(st.lists(st.sampled_from(sorted(GOOD)), unique=True, max_size=5))
    kwargs = {k: draw(GOOD[k]) for k in keys}
    for key in draw(st.lists(st.sampled_from([*sorted(GOOD), "no_such_kwarg"]), max_size=2)):
        kwargs[key] = draw(JUNK)
    kwargs.setdefault("speech", False)  # synthesis is fuzzed elsewhere; keep examples fast
    kwargs.setdefault("resolution", 32)
    return kwargs


@SHARED
@given(kwargs=env_kwargs(), env_id=st.sampled_from(ALL_ENVS))
def test_env_kwargs_work_or_raise_a_config_error(env_id, kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy or gymnasium warning escapes either
        try:
            env = gym.make(env_id, **kwargs)
        except ConfigError as exc:
            assert str(exc)  # names what is wrong
            return
        try:
            obs, info = env.reset(seed=0)
            assert env.observation_space.contains(obs)
            assert 0 < info["target_grasps_count"] <= len(info["target_grasps"])
        finally:
            env.close()


ACTION_DTYPES = ["float32", "float64", "int32", "int64", "bool", "complex64", "object", "<U4"]


@st.composite
def plausible_actions(draw):
    """Rectangles a policy might output for a 48x48 image: most inside the Box."""
    inside, edge = st.floats(0.5, 47.0), st.sampled_from([-49.0, -48.0, 95.0, 96.0, 200.0])
    centre = st.one_of(inside, inside, inside, edge)
    side = st.one_of(*[st.floats(0.5, 90.0)] * 3, st.sampled_from([0.0, 1e-4, 96.0, 96.5, -3.0]))
    angle = st.one_of(st.floats(-3.1, 3.1), st.sampled_from([-3.5, math.pi, 3.2]))
    values = [draw(centre), draw(centre), draw(angle), draw(side), draw(side)]
    return np.array(values, dtype=draw(st.sampled_from(["float32", "float64"])))


@st.composite
def junk_actions(draw):
    """Arrays of any dtype and shape around the action space, finite or not."""
    shape = draw(st.sampled_from([(5,), (5,), (5,), (4,), (6,), (1, 5), ()]))
    values = draw(
        st.lists(
            st.one_of(
                st.floats(-50.0, 100.0),
                st.floats(allow_nan=True, allow_infinity=True),
                st.sampled_from([0.0, -1.0, 1e300, -1e-9, 2 * math.pi]),
            ),
            min_size=int(np.prod(shape)),
            max_size=int(np.prod(shape)),
        )
    )
    dtype = draw(st.sampled_from(ACTION_DTYPES))
    array = np.array(values, dtype=np.float64).reshape(shape)
    if dtype == "object":
        return array.astype(object)
    with np.errstate(all="ignore"):
        return array.astype(dtype)


@pytest.fixture(scope="module", params=ALL_ENVS)
def small_env(request):
    env = gym.make(request.param, resolution=48, speech=False)
    env.reset(seed=1)
    yield env
    env.close()


@SHARED
@given(action=st.one_of(plausible_actions(), plausible_actions(), junk_actions()))
def test_actions_step_or_raise_and_nothing_outside_the_box_succeeds(small_env, action):
    env = small_env
    with np.errstate(all="ignore"):
        inside = (
            action.dtype.kind in "iuf"
            and action.shape == env.action_space.shape
            and bool(np.all(np.isfinite(action.astype(np.float64))))
            and env.action_space.contains(action.astype(np.float32))
        )
    hypothesis.event("inside the Box" if inside else "outside the Box")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            _, reward, terminated, _, info = env.step(action)
        except InvalidActionError as exc:
            assert not inside, f"refused an action inside the Box: {exc}"
            return
        except S2GError as exc:
            pytest.fail(f"{type(exc).__name__} for {action!r}: {exc}")
    assert inside, f"stepped an action outside the Box: {action!r}"
    assert reward in (0.0, 1.0) and isinstance(info["success"], bool)
    if terminated:
        env.reset(seed=2)
