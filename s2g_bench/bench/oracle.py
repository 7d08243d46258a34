"""The scripted ground-truth oracle: executes a ground-truth rectangle of the current target.

It measures the world itself (planning, physics, scoring) with perfect perception, so its
success rate is the ceiling any policy can reach in execution.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np
from tqdm import tqdm


def oracle_action(info: dict) -> np.ndarray:
    """A ground-truth rectangle of the current target, preferring the commanded part.

    Among the candidates it takes the one nearest the middle of the target's rectangles, a
    stable choice that avoids grasps at a part's very end.
    """
    rects = np.asarray(info["target_grasps"], np.float32)
    if rects.shape[0] == 0:
        return np.array([-1, -1, 0, 0, 0], np.float32)  # scored as outside the image
    parts = list(info.get("target_grasp_parts", ()))
    want = [i for i, p in enumerate(parts) if p == info.get("target_part")]
    pool = rects[want] if want else rects
    middle = pool[:, :2].mean(axis=0)
    return pool[int(np.argmin(np.linalg.norm(pool[:, :2] - middle, axis=1)))]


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
