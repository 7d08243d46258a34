"""From predicted maps to top-1 grasp rectangles in the 224x224 image (GR-ConvNet style)."""

from __future__ import annotations

import numpy as np

from s2g_bench.data.grasp_maps import SMOOTHING, maps_to_rects


def maps_to_image_rects(
    maps: np.ndarray,
    cfg,
    num: int = 1,
    within: np.ndarray | None = None,
    sigmas: tuple[float, float, float] = SMOOTHING,
) -> np.ndarray:
    """(B, 4, h, w) maps -> (B, 5) top-1 (or (B, num, 5)) rectangles in image pixels.

    Args:
        maps: Raw map predictions of a :class:`~s2g_bench.models.teacher.Teacher`.
        cfg: Its :class:`~s2g_bench.models.teacher.TeacherConfig` (crop, scale, jaw height).
        num: Rectangles per sample; 1 gives (B, 5).
        within: (B, h, w) bool, peaks only inside each sample's mask (map pixels, over the
            crop; e.g. :meth:`~s2g_bench.data.dataset.GraspDataset.target_mask`); None: anywhere.
        sigmas: The maps' smoothing (:func:`~s2g_bench.data.grasp_maps.smooth_maps`).
    """
    top, left = cfg.crop[0], cfg.crop[1]
    out = []
    for b, m in enumerate(maps):
        allowed = None if within is None else np.asarray(within[b], bool)
        rects = maps_to_rects(m, cfg.map_scale, cfg.height_ratio, num, allowed, sigmas)
        rects[:, 0] += left
        rects[:, 1] += top
        out.append(rects)
    arr = np.stack(out)
    return arr[:, 0] if num == 1 else arr
