"""The env registry: versioned ids, registered on ``import s2g_bench``.

Each id has an entry point (``gym.make``) and a vector entry point (``gym.make_vec(id,
num_envs=n)`` without a vectorization mode: parallel spawned workers, see
:mod:`s2g_bench.envs.vector`).
"""

from __future__ import annotations

import gymnasium as gym

ALL_ENVS: tuple[str, ...] = ("S2G-SingleObject-v0", "S2G-MultiObject-v0")

_ENTRY_POINTS = {
    "S2G-SingleObject-v0": "s2g_bench.envs.single_object:SingleObjectEnv",
    "S2G-MultiObject-v0": "s2g_bench.envs.multi_object:MultiObjectEnv",
}
# TimeLimit steps, a guard above the envs' own ends: a single-object episode takes one step, a
# multi-object one at most four (three targets plus the spare attempt of order="any"), so
# neither is ever truncated at its last step.
_MAX_EPISODE_STEPS = {"S2G-SingleObject-v0": 3, "S2G-MultiObject-v0": 5}
_VECTOR_ENTRY_POINTS = {
    "S2G-SingleObject-v0": "s2g_bench.envs.vector:make_single_object_vec",
    "S2G-MultiObject-v0": "s2g_bench.envs.vector:make_multi_object_vec",
}


def register_envs() -> None:
    """Registers every id in :data:`ALL_ENVS` with Gymnasium (idempotent)."""
    for env_id in ALL_ENVS:
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point=_ENTRY_POINTS[env_id],
                vector_entry_point=_VECTOR_ENTRY_POINTS[env_id],
                max_episode_steps=_MAX_EPISODE_STEPS[env_id],
            )
