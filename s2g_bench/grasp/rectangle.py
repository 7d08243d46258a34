"""Oriented grasp rectangles in image pixels, the benchmark's action format.

A rectangle is ``[cx, cy, angle, width, height]`` (the Grasp-Anything convention): centre in
pixels, ``angle`` in radians counter-clockwise as seen on screen from the image ``u`` axis to the
jaws' opening direction, ``width`` the jaw opening and ``height`` the jaw size, both in pixels.
Since the v axis points down, the opening direction in pixel coordinates is
``(cos angle, -sin angle)``.
"""

from __future__ import annotations

import numpy as np


def wrap_angle(angle: np.ndarray | float) -> np.ndarray:
    """Wraps angles to [-pi/2, pi/2): a rectangle turned by pi is the same rectangle."""
    return (np.asarray(angle, np.float64) + np.pi / 2) % np.pi - np.pi / 2


def opening_direction(angle: np.ndarray | float) -> np.ndarray:
    """Unit pixel vector(s) (..., 2) along which the jaws open."""
    angle = np.asarray(angle, np.float64)
    return np.stack([np.cos(angle), -np.sin(angle)], axis=-1)


def corners(rects: np.ndarray) -> np.ndarray:
    """Corners of rectangles, counter-clockwise on screen.

    Args:
        rects: (N, 5) or (5,) ``[cx, cy, angle, width, height]``.

    Returns:
        (N, 4, 2) or (4, 2) pixel coordinates.
    """
    rects = np.asarray(rects, np.float64)
    single = rects.ndim == 1
    rects = np.atleast_2d(rects)
    along = opening_direction(rects[:, 2]) * (rects[:, 3:4] / 2)  # (N, 2)
    across = np.stack([-along[:, 1], along[:, 0]], axis=1)
    across *= (rects[:, 4] / np.maximum(rects[:, 3], 1e-9))[:, None]
    centre = rects[:, :2]
    out = np.stack(
        [
            centre - along - across,
            centre + along - across,
            centre + along + across,
            centre - along + across,
        ],
        axis=1,
    )
    return out[0] if single else out


def from_jaw_points(p_a: np.ndarray, p_b: np.ndarray, height: np.ndarray) -> np.ndarray:
    """Rectangles whose jaws sit at pixel points ``p_a`` and ``p_b``: (N, 5) float32.

    Args:
        p_a: (N, 2) pixel position of one jaw.
        p_b: (N, 2) pixel position of the other jaw.
        height: (N,) jaw size, pixels.
    """
    p_a, p_b = np.atleast_2d(p_a), np.atleast_2d(p_b)
    delta = p_b - p_a
    centre = (p_a + p_b) / 2
    angle = wrap_angle(np.arctan2(-delta[:, 1], delta[:, 0]))
    width = np.linalg.norm(delta, axis=1)
    return np.column_stack([centre, angle, width, np.broadcast_to(height, width.shape)]).astype(
        np.float32
    )
