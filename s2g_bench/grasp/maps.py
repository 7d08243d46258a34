"""Grasp rectangles to the four training maps and back (GR-ConvNet and LGD's convention).

The maps of one sample are ``quality``, ``cos 2theta``, ``sin 2theta`` and ``width``: inside the
*compact* rectangle of each ground-truth grasp (its opening shrunk to a third, full jaw height)
quality is 1, the angle maps hold the doubled rectangle angle (so a grasp turned by pi maps to
the same values) and width holds the opening divided by half the map height, clipped to [0, 1].
Decoding smooths the maps with Gaussians (sigma 2 for quality, cos and sin, 1 for width) and
takes the peaks of quality, as GR-ConvNet's ``post_process_output`` and ``detect_grasps`` do;
:func:`maps_to_image_rects` does it for a batch of a network's maps over its crop and returns
rectangles in image pixels.
"""

from __future__ import annotations

from typing import Protocol

import cv2
import numpy as np
from scipy import ndimage

from s2g_bench.errors import ConfigError
from s2g_bench.grasp import rectangle

MAP_NAMES = ("quality", "cos", "sin", "width")
COMPACT = 1.0 / 3.0  # share of the opening the quality region covers
# Gaussian sigmas, map pixels, of quality, of cos and sin, and of width (GR-ConvNet's values).
SMOOTHING = (2.0, 2.0, 1.0)


def rects_to_maps(rects: np.ndarray, size: int | tuple[int, int], scale: float = 1.0) -> np.ndarray:
    """Rasterises grasp rectangles into training maps.

    Args:
        rects: (K, 5) ``[cx, cy, angle, width, height]`` in source pixels.
        size: Map side, or ``(height, width)``, pixels.
        scale: Map pixels per source pixel (e.g. 0.5 for 224 -> 112).

    Returns:
        (4, H, W) float32: quality, cos 2theta, sin 2theta, width / (H / 2) clipped to 1.
    """
    rows, cols = (size, size) if isinstance(size, int) else size
    maps = np.zeros((4, rows, cols), np.float32)
    rects = np.asarray(rects, np.float64).reshape(-1, 5)
    for cx, cy, angle, width, height in rects:
        compact = np.array([cx * scale, cy * scale, angle, width * scale * COMPACT, height * scale])
        poly = rectangle.corners(compact) - 0.5  # pixel centres sit at integer + 0.5
        mask = np.zeros((rows, cols), np.uint8)
        cv2.fillPoly(mask, [np.round(poly * 16).astype(np.int32)], 1, lineType=cv2.LINE_8, shift=4)
        if not mask.any():  # sub-pixel rectangle: mark its centre pixel
            u, v = int(cx * scale), int(cy * scale)
            if 0 <= u < cols and 0 <= v < rows:
                mask[v, u] = 1
        on = mask.astype(bool)
        maps[0][on] = 1.0
        maps[1][on] = np.cos(2 * angle)
        maps[2][on] = np.sin(2 * angle)
        maps[3][on] = min(width * scale / (rows / 2), 1.0)
    return maps


def smooth_maps(maps: np.ndarray, sigmas: tuple[float, float, float] = SMOOTHING) -> np.ndarray:
    """Gaussian-smoothed maps (..., 4, H, W) -> quality, angle (radians), width (map pixels).

    ``sigmas``: of quality, of cos and sin, and of width, map pixels (0: that map unsmoothed).
    """
    maps = np.asarray(maps, np.float64)
    size = maps.shape[-2]  # widths are normalised by half the map height

    def smooth(x: np.ndarray, sigma: float) -> np.ndarray:
        return ndimage.gaussian_filter(x, sigma, axes=(-2, -1)) if sigma > 0 else x

    q = smooth(maps[..., 0, :, :], sigmas[0])
    # Smoothing cos and sin (not the angle) keeps the direction where the maps fade to 0.
    cos2 = smooth(maps[..., 1, :, :], sigmas[1])
    sin2 = smooth(maps[..., 2, :, :], sigmas[1])
    angle = 0.5 * np.arctan2(sin2, cos2)
    width = smooth(maps[..., 3, :, :], sigmas[2]) * (size / 2)
    return np.stack([q, angle, width], axis=-3)


def peak_local_max(
    image: np.ndarray, num_peaks: int = 1, min_distance: int = 5, threshold_abs: float = -np.inf
) -> np.ndarray:
    """Row-column peaks of a 2-D map, strongest first (scikit-image's ``peak_local_max``).

    Returns:
        (P, 2) int ``(row, col)``; the global maximum first, so ``num_peaks=1`` is the argmax.
    """
    local = ndimage.maximum_filter(image, size=2 * min_distance + 1, mode="nearest") == image
    rows, cols = np.nonzero(local & (image >= threshold_abs))
    if rows.size == 0:
        peak = np.unravel_index(np.argmax(image), image.shape)
        rows, cols = np.atleast_1d(peak[0]), np.atleast_1d(peak[1])
    order = np.lexsort((cols, rows, -image[rows, cols]))[:num_peaks]
    return np.stack([rows[order], cols[order]], axis=1)


def maps_to_rects(
    maps: np.ndarray,
    scale: float = 1.0,
    height_ratio: float = 0.5,
    num: int = 1,
    within: np.ndarray | None = None,
    sigmas: tuple[float, float, float] = SMOOTHING,
) -> np.ndarray:
    """Decodes one sample's predicted maps into its best rectangles.

    Args:
        maps: (4, H, W) raw map predictions (quality, cos 2theta, sin 2theta, width).
        scale: Map pixels per output pixel (as in :func:`rects_to_maps`).
        height_ratio: Jaw height as a share of the predicted opening.
        num: Number of rectangles, strongest quality peak first.
        within: (H, W) bool, look for peaks only there (after smoothing); None: everywhere.
            For diagnostics, e.g. an oracle that knows the target's pixels.
        sigmas: The smoothing of :func:`smooth_maps`.

    Returns:
        (num, 5) float32 ``[cx, cy, angle, width, height]`` in output pixels.
    """
    q, angle, width = smooth_maps(maps, sigmas)
    if within is not None:
        if within.shape != q.shape or not within.any():
            raise ConfigError(f"within must be a non-empty {q.shape} mask, got {within.shape}")
        q = np.where(within, q, -np.inf)
    peaks = peak_local_max(q, num_peaks=num)
    out = []
    for r, c in peaks:
        w = max(float(width[r, c]), 1.0) / scale
        out.append([(c + 0.5) / scale, (r + 0.5) / scale, angle[r, c], w, w * height_ratio])
    rects = np.asarray(out, np.float32)
    rects[:, 2] = rectangle.wrap_angle(rects[:, 2])
    return rects


class MapFrame(Protocol):
    """Where a network's maps lie in the image, and the jaw height it predicts (plain numbers;
    a :class:`~s2g_bench.models.teacher.TeacherConfig` is one)."""

    @property
    def crop(self) -> tuple[int, int, int, int]: ...  # (top, left, height, width), image pixels

    @property
    def map_scale(self) -> float: ...  # map pixels per image pixel

    @property
    def height_ratio(self) -> float: ...  # jaw height over opening


def maps_to_image_rects(
    maps: np.ndarray,
    frame: MapFrame,
    num: int = 1,
    within: np.ndarray | None = None,
    sigmas: tuple[float, float, float] = SMOOTHING,
) -> np.ndarray:
    """(B, 4, h, w) maps -> (B, 5) top-1 (or (B, num, 5)) rectangles in image pixels.

    Args:
        maps: Raw map predictions over the crop ``frame.crop``.
        frame: The crop, map scale and jaw height of the network that made them.
        num: Rectangles per sample; 1 gives (B, 5).
        within: (B, h, w) bool, peaks only inside each sample's mask (map pixels, over the
            crop; e.g. :meth:`~s2g_bench.data.dataset.GraspDataset.target_mask`); None: anywhere.
        sigmas: The maps' smoothing (:func:`smooth_maps`).
    """
    top, left = frame.crop[0], frame.crop[1]
    out = []
    for b, m in enumerate(maps):
        allowed = None if within is None else np.asarray(within[b], bool)
        rects = maps_to_rects(m, frame.map_scale, frame.height_ratio, num, allowed, sigmas)
        rects[:, 0] += left
        rects[:, 1] += top
        out.append(rects)
    arr = np.stack(out)
    return arr[:, 0] if num == 1 else arr
