"""The env registry: versioned ids, registered on ``import s2g_bench``."""

from __future__ import annotations

import gymnasium as gym

ALL_ENVS: tuple[str, ...] = ("S2G-SingleObject-v0", "S2G-MultiObject-v0")

_ENTRY_POINTS = {
    "S2G-SingleObject-v0": "s2g_bench.envs.single_object:SingleObjectEnv",
    "S2G-MultiObject-v0": "s2g_bench.envs.multi_object:MultiObjectEnv",
}


def register_envs() -> None:
    """Registers every id in :data:`ALL_ENVS` with Gymnasium (idempotent)."""
    for env_id in ALL_ENVS:
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=_ENTRY_POINTS[env_id], max_episode_steps=3)
