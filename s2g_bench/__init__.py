"""s2g-bench: a MuJoCo benchmark for speech-conditioned robot grasping.

Importing the package registers the Gymnasium envs (see ``s2g_bench.envs.registration``).
Offscreen rendering needs ``MUJOCO_GL`` before mujoco is imported: it defaults to ``egl`` here.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from s2g_bench.envs.registration import ALL_ENVS, register_envs  # noqa: E402

__version__ = "0.1.0"
__all__ = ["ALL_ENVS", "register_envs"]

register_envs()
