"""s2g-bench: a MuJoCo benchmark for speech-conditioned robot grasping.

Importing the package registers the Gymnasium envs (see ``s2g_bench.envs.registration``).
Offscreen rendering needs ``MUJOCO_GL`` before mujoco is imported: it defaults to ``egl`` here.
"""

import ctypes.util
import os

os.environ.setdefault("MUJOCO_GL", "egl")
if os.environ["MUJOCO_GL"] == "osmesa" and ctypes.util.find_library("OSMesa") is None:
    # mujoco itself fails deep inside PyOpenGL at import time in this case; say why first.
    from s2g_bench.errors import RenderBackendError

    raise RenderBackendError(
        "MUJOCO_GL=osmesa but libOSMesa is not installed: apt-get install libosmesa6, "
        "or use MUJOCO_GL=egl"
    )

from s2g_bench.envs.registration import ALL_ENVS, register_envs  # noqa: E402

__version__ = "0.1.0"
__all__ = ["ALL_ENVS", "register_envs"]

register_envs()
