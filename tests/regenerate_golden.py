"""Regenerates the golden head-camera frames used by tests/test_golden_frames.py.

    MUJOCO_GL=egl .venv/bin/python tests/regenerate_golden.py

Run it only when a change to the world's look is intended, and say so in the commit.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import gymnasium as gym  # noqa: E402

import s2g_bench  # noqa: E402

GOLDEN = Path(__file__).parent / "golden"
CASES = {"S2G-SingleObject-v0": 0, "S2G-MultiObject-v0": 1}


def frame(env_id: str, seed: int):
    env = gym.make(env_id, resolution=64, speech=False)
    obs, _ = env.reset(seed=seed)
    env.close()
    return obs["rgb"]


if __name__ == "__main__":
    GOLDEN.mkdir(exist_ok=True)
    for env_id, seed in CASES.items():
        path = GOLDEN / f"{env_id}_seed{seed}_64.png"
        cv2.imwrite(str(path), frame(env_id, seed)[:, :, ::-1])
        print(path)
    del s2g_bench
