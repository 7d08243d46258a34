"""The envs vectorised the Gymnasium way: ``gym.make_vec`` in ``sync`` and ``async`` mode, and
with the registered vector entry point, gives, seed for seed, the single envs' observations,
rewards and ``info``."""

import multiprocessing as mp
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import s2g_bench
from s2g_bench.envs.base import MAX_TARGET_GRASPS
from s2g_bench.envs.oracle import oracle_action
from s2g_bench.envs.vector import ASYNC_KWARGS
from s2g_bench.errors import RenderBackendError

KWARGS = {"resolution": 64, "speech": False}
SEED, N, STEPS = 7, 2, 2
ORACLE_KEYS = ("target_grasps", "target_grasps_count", "target_grasp_parts", "target_part")
COMPARED = ("target", "target_grasps", "target_grasps_count", "objects", "speech_seed")


def _oracle(info: dict, i: int | None = None) -> np.ndarray:
    return oracle_action({k: info[k] if i is None else info[k][i] for k in ORACLE_KEYS})


@pytest.fixture(scope="module", params=s2g_bench.ALL_ENVS)
def reference(request):
    """(env id, per step: [(obs, reward, terminated, info)] of each single env).

    A terminated env is reset (unseeded) on the next step, as the vector envs' default
    autoreset (``NEXT_STEP``) does, with reward 0.
    """
    env_id = request.param
    steps = []
    envs = [gym.make(env_id, **KWARGS) for _ in range(N)]
    first = [env.reset(seed=SEED + i) for i, env in enumerate(envs)]
    steps.append([(obs, 0.0, False, info) for obs, info in first])
    for _ in range(STEPS):
        row = []
        for env, (_, _, terminated, info) in zip(envs, steps[-1], strict=True):
            if terminated:
                obs, info = env.reset()
                row.append((obs, 0.0, False, info))
            else:
                obs, reward, terminated, _, info = env.step(_oracle(info))
                row.append((obs, reward, terminated, info))
        steps.append(row)
    for env in envs:
        env.close()
    return env_id, steps


def _check(vec, ref_steps) -> None:
    obs, info = vec.reset(seed=SEED)  # sub-env i gets SEED + i
    _compare(obs, np.zeros(N), np.zeros(N, bool), info, ref_steps[0])
    assert info["target_grasps"].shape == (N, MAX_TARGET_GRASPS, 5)
    assert info["target_grasps_count"].shape == (N,)
    for ref in ref_steps[1:]:
        actions = np.stack([_oracle(info, i) for i in range(N)])
        obs, reward, terminated, truncated, info = vec.step(actions)
        assert not truncated.any()
        _compare(obs, reward, terminated, info, ref)


def _compare(obs, reward, terminated, info, ref) -> None:
    for i, (r_obs, r_reward, r_terminated, r_info) in enumerate(ref):
        assert np.array_equal(obs["rgb"][i], r_obs["rgb"])
        assert np.array_equal(obs["depth"][i], r_obs["depth"])
        assert obs["instruction"][i] == r_obs["instruction"]
        assert reward[i] == r_reward and terminated[i] == r_terminated
        for key in COMPARED + (("success", "failure_reason") if "success" in r_info else ()):
            assert info[f"_{key}"][i], key
            assert np.array_equal(np.asarray(info[key][i]), np.asarray(r_info[key])), key


@pytest.mark.parametrize("mode", ["sync", "async", None])
def test_make_vec_matches_the_single_envs(reference, mode):
    env_id, ref_steps = reference
    # async: a process that has rendered (this one) must start its workers with spawn, and a
    # Text observation needs pipes, not shared memory (ASYNC_KWARGS). None: the registered
    # vector entry point, which sets both.
    vector_kwargs = ASYNC_KWARGS if mode == "async" else {}
    vec = gym.make_vec(
        env_id, num_envs=N, vectorization_mode=mode, vector_kwargs=vector_kwargs, **KWARGS
    )
    try:
        assert vec.single_action_space == gym.make(env_id, **KWARGS).action_space
        _check(vec, ref_steps)
    finally:
        vec.close()


def test_async_fork_after_rendering_fails_fast_with_a_hint():
    """Forked workers of a process that has rendered would hang in OpenGL; they refuse."""
    env = gym.make("S2G-SingleObject-v0", **KWARGS)
    env.reset(seed=0)  # this process has a GL context now
    vec = gym.make_vec(
        "S2G-SingleObject-v0",
        num_envs=1,
        vectorization_mode="async",
        vector_kwargs={"context": "fork", "shared_memory": False},
        **KWARGS,
    )
    try:
        vec.reset_async(seed=0)
        with pytest.raises(RenderBackendError, match="forked from it.*'spawn'"):
            vec.reset_wait(timeout=60)
    finally:
        vec.close(terminate=True)
        env.close()


@pytest.mark.skipif("fork" not in mp.get_all_start_methods(), reason="no fork on this OS")
def test_async_with_the_default_context_works_from_a_fresh_process():
    """``make_vec(id, vectorization_mode="async")`` as a script's first use of the env (the
    issue's hang): the parent builds no renderer before the workers fork."""
    script = (
        "import gymnasium as gym, numpy as np, s2g_bench\n"
        "vec = gym.make_vec('S2G-SingleObject-v0', num_envs=2, vectorization_mode='async',"
        " vector_kwargs={'shared_memory': False}, resolution=64, speech=False)\n"
        "vec.reset_async(seed=0)\n"
        "obs, info = vec.reset_wait(timeout=60)\n"
        "assert obs['rgb'].shape == (2, 64, 64, 3) and obs['rgb'].std() > 5\n"
        "assert all(' the ' in text and len(text) < 120 for text in obs['instruction'])\n"
        "vec.close()\n"
        "print('ok')\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr[-2000:]
