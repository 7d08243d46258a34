"""The scripted ground-truth oracle run: executes a ground-truth rectangle of the current target
(:func:`~s2g_bench.envs.oracle.oracle_action`) in every episode.

It measures the world itself (planning, physics, scoring) with perfect perception, so its
success rate is the ceiling any policy can reach in execution.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import gymnasium as gym
from tqdm import tqdm

from s2g_bench.envs.oracle import oracle_action


@dataclass
class OracleReport:
    """Success counts of an oracle run."""

    env_id: str
    object_split: str
    episodes: int = 0
    successes: int = 0
    reasons: Counter = field(default_factory=Counter)

    @property
    def rate(self) -> float:
        return self.successes / max(self.episodes, 1)

    def line(self) -> str:
        reasons = ", ".join(f"{k}: {v}" for k, v in self.reasons.most_common()) or "none"
        return (
            f"{self.env_id} [{self.object_split}] oracle success {self.successes}/"
            f"{self.episodes} = {self.rate:.3f} (failures: {reasons})"
        )


def run_oracle(
    env_id: str,
    episodes: int,
    seed: int = 0,
    object_split: str = "seen",
    resolution: int = 224,
    progress: bool = True,
) -> OracleReport:
    """Runs the oracle for ``episodes`` episodes seeded ``seed, seed+1, ...``."""
    # The oracle reads no speech: skip synthesis.
    env = gym.make(env_id, object_split=object_split, resolution=resolution, speech=False)
    report = OracleReport(env_id, object_split)
    try:
        for ep in tqdm(range(episodes), desc=f"{env_id} {object_split}", disable=not progress):
            _, info = env.reset(seed=seed + ep)
            done = False
            while not done:
                _, _, terminated, truncated, info = env.step(oracle_action(info))
                done = terminated or truncated
                if not info["success"]:
                    report.reasons[info["failure_reason"]] += 1
            ok = info.get("episode_success", info["success"])
            report.episodes += 1
            report.successes += int(ok)
    finally:
        env.close()
    return report
