"""The ground-truth oracle's action, read from an S2G env's ``info``.

An env's ``info`` holds the current target's ground-truth rectangles (``target_grasps``, padded
with zero rows after the first ``target_grasps_count``), their parts (``target_grasp_parts``)
and the commanded part (``target_part``); the oracle executes one of them, so it sees the world
with perfect perception. The runners that use it (:func:`~s2g_bench.bench.oracle.run_oracle`,
the ``gt-oracle`` policy, the recordings of :mod:`s2g_bench.viz.record`) sit above the envs and
import it from here.
"""

from __future__ import annotations

import numpy as np

from s2g_bench.envs.actions import NO_GRASP


def oracle_action(info: dict) -> np.ndarray:
    """A ground-truth rectangle of the current target, preferring the commanded part.

    Among the candidates it takes the one nearest the middle of the target's rectangles, a
    stable choice that avoids grasps at a part's very end. ``info["target_grasps"]`` may be the
    env's padded (16, 5) array with ``target_grasps_count`` or a (K, 5) array; without a count,
    all-zero rows are padding (a ground-truth rectangle has a positive width).
    """
    rects = np.asarray(info["target_grasps"], np.float32).reshape(-1, 5)
    if "target_grasps_count" in info:
        rects = rects[: int(info["target_grasps_count"])]
    else:
        rects = rects[np.any(rects != 0, axis=1)]
    if rects.shape[0] == 0:
        return NO_GRASP.copy()  # scored as outside the image
    parts = list(info.get("target_grasp_parts", ()))
    want = [i for i, p in enumerate(parts) if p == info.get("target_part")]
    pool = rects[want] if want else rects
    middle = pool[:, :2].mean(axis=0)
    return pool[int(np.argmin(np.linalg.norm(pool[:, :2] - middle, axis=1)))]
