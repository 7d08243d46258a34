"""The envs' action space, a grasp rectangle in head-camera pixels, and the check of an action.

The ``Box`` holds what a rectangle can be: its centre within one image size of the image (a
centre outside the image itself is a scored failure, ``outside_image``, not an error), its
angle in [-pi, pi] and its width and height positive and at most twice the image's longer
side. :func:`check_action` refuses anything else with an :class:`InvalidActionError` that
names the offending values, before any physics runs.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from s2g_bench.errors import InvalidActionError

ACTION_FIELDS = ("cx", "cy", "angle", "width", "height")
MIN_SIDE = 1e-3  # pixels: the narrowest width or height of a rectangle
MAX_SIDE_FACTOR = 2  # width and height at most this many times the image's longer side
# "No grasp": the centre outside the image, one pixel a side; in the Box, scored outside_image.
NO_GRASP = np.array([-1, -1, 0, 1, 1], np.float32)


def action_space(width: int, height: int) -> spaces.Box:
    """The ``Box(5,)`` float32 of ``[cx, cy, angle, width, height]`` for a W x H image.

    Bounds: ``cx`` in [-W, 2W - 1], ``cy`` in [-H, 2H - 1] (pixels), ``angle`` in [-pi, pi]
    (radians), width and height in [``MIN_SIDE``, ``MAX_SIDE_FACTOR * max(W, H)``] (pixels).
    """
    side = float(MAX_SIDE_FACTOR * max(width, height))
    return spaces.Box(
        low=np.array([-width, -height, -np.pi, MIN_SIDE, MIN_SIDE], np.float32),
        high=np.array([2 * width - 1, 2 * height - 1, np.pi, side, side], np.float32),
        dtype=np.float32,
    )


def check_action(action: Any, space: spaces.Box) -> np.ndarray:
    """Checks an action against ``space``; returns it as a (5,) float64 array.

    Raises:
        InvalidActionError: unless the action is a (5,) array (or sequence) of real numbers
            (integer or floating, not bool, complex, object or string), finite, inside the Box.
    """
    if isinstance(action, list | tuple) and any(isinstance(v, bool | np.bool_) for v in action):
        raise InvalidActionError(
            f"action must hold real numbers, got a bool in {list(action)!r}: "
            "[cx, cy, angle, width, height] in pixels and radians"
        )
    try:
        arr = np.asarray(action)
    except (TypeError, ValueError) as exc:
        raise InvalidActionError(
            f"action must be a (5,) array [cx, cy, angle, width, height], got {action!r} ({exc})"
        ) from None
    if arr.dtype.kind not in "iuf":
        raise InvalidActionError(
            f"action must hold real numbers (an integer or floating dtype), got dtype "
            f"{arr.dtype} in {_show(action)}"
        )
    if arr.shape != (5,):
        raise InvalidActionError(
            f"action must have shape (5,) [cx, cy, angle, width, height], got {arr.shape}"
        )
    arr = arr.astype(np.float64)
    if not np.all(np.isfinite(arr)):
        raise InvalidActionError(f"action holds NaN or inf: {arr.tolist()}")
    low, high = space.low.astype(np.float64), space.high.astype(np.float64)
    outside = [
        f"{name} {value:g} not in [{lo:g}, {hi:g}]"
        for name, value, lo, hi in zip(ACTION_FIELDS, arr, low, high, strict=True)
        if not lo <= value <= hi
    ]
    if outside:
        raise InvalidActionError(
            f"action {arr.tolist()} is outside the action space: {'; '.join(outside)} "
            "(centre within one image size of the image, angle in radians, width and height "
            "in pixels; see env.action_space)"
        )
    return arr


def _show(action: Any) -> str:
    text = repr(action.tolist() if isinstance(action, np.ndarray) else action)
    return text if len(text) <= 120 else text[:117] + "..."
