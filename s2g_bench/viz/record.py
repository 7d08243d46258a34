"""Recording oracle episodes to Rerun files, for ``s2g-bench record``."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym

from s2g_bench.envs.oracle import oracle_action
from s2g_bench.viz.recorder import RerunRecorder


def record_oracle_episodes(
    env_id: str, episodes: int, seed: int, out_dir: str | Path, **env_kwargs
) -> list[Path]:
    """Runs the ground-truth oracle for ``episodes`` episodes and records each to ``.rrd``."""
    env_kwargs.setdefault("speech", False)  # the oracle needs no audio
    env = RerunRecorder(gym.make(env_id, **env_kwargs), out_dir)
    try:
        for ep in range(episodes):
            _, info = env.reset(seed=seed + ep)
            done = False
            while not done:
                _, _, terminated, truncated, info = env.step(oracle_action(info))
                done = terminated or truncated
    finally:
        env.close()
    return list(env.paths)
