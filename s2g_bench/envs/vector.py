"""The envs' vector entry points: ``gym.make_vec(id, num_envs=n)`` with no vectorization mode.

They run the ``n`` envs in parallel, each in a worker process started with ``spawn`` (an
OpenGL context does not survive a fork) that builds its own renderer, and pass observations
through pipes rather than shared memory: Gymnasium 1.4's ``AsyncVectorEnv`` reads a ``Text``
observation (``instruction``) from shared memory once, when it starts, so with shared memory
every later ``instruction`` would be stale. The same settings make the explicit mode right:
``gym.make_vec(id, n, vectorization_mode="async", vector_kwargs=ASYNC_KWARGS)``.
``vectorization_mode="sync"`` needs nothing.
"""

from __future__ import annotations

from functools import partial
from typing import Any

import gymnasium as gym

ASYNC_KWARGS: dict[str, Any] = {"context": "spawn", "shared_memory": False}


def _make_one(env_id: str, kwargs: dict[str, Any]) -> gym.Env:
    """One env of a vector env; importing this module in a worker registers the ids."""
    return gym.make(env_id, **kwargs)


def _make_vec(env_id: str, num_envs: int, **kwargs: Any) -> gym.vector.VectorEnv:
    if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
        from s2g_bench.errors import ConfigError

        raise ConfigError(f"num_envs must be a positive integer, got {num_envs!r}")
    fns = [partial(_make_one, env_id, dict(kwargs)) for _ in range(num_envs)]
    return gym.vector.AsyncVectorEnv(fns, **ASYNC_KWARGS)


def make_single_object_vec(num_envs: int = 1, **kwargs: Any) -> gym.vector.VectorEnv:
    """``num_envs`` parallel ``S2G-SingleObject-v0`` envs (kwargs as :func:`gym.make`'s)."""
    return _make_vec("S2G-SingleObject-v0", num_envs, **kwargs)


def make_multi_object_vec(num_envs: int = 1, **kwargs: Any) -> gym.vector.VectorEnv:
    """``num_envs`` parallel ``S2G-MultiObject-v0`` envs (kwargs as :func:`gym.make`'s)."""
    return _make_vec("S2G-MultiObject-v0", num_envs, **kwargs)
