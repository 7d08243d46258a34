"""The grasp metric against independent computations: rasterised IoU and analytic cases."""

import numpy as np
import pytest

from s2g_bench.grasp import rectangle
from s2g_bench.grasp.metrics import (
    angle_difference,
    grasp_success,
    harmonic_mean,
    rect_iou,
    seen_unseen,
)


def _raster_iou(a: np.ndarray, b: np.ndarray, step: float = 0.05) -> float:
    """IoU by counting sample points inside each rectangle (projection onto its axes)."""
    pts = np.stack(np.meshgrid(np.arange(-40, 40, step), np.arange(-40, 40, step)), -1).reshape(
        -1, 2
    )

    def inside(r: np.ndarray) -> np.ndarray:
        d = pts - r[:2]
        along = rectangle.opening_direction(r[2])
        across = np.array([-along[1], along[0]])
        return (np.abs(d @ along) <= r[3] / 2) & (np.abs(d @ across) <= r[4] / 2)

    ia, ib = inside(a), inside(b)
    return (ia & ib).sum() / max((ia | ib).sum(), 1)


def test_iou_analytic_cases():
    assert rect_iou([0, 0, 0, 2, 2], [0, 0, 0, 2, 2]) == pytest.approx(1.0)
    assert rect_iou([0, 0, 0, 2, 2], [1, 0, 0, 2, 2]) == pytest.approx(1 / 3)
    assert rect_iou([0, 0, 0, 2, 2], [5, 0, 0, 2, 2]) == 0.0
    # A square turned 45 degrees over itself: the overlap is a regular octagon.
    assert rect_iou([0, 0, 0, 2, 2], [0, 0, np.pi / 4, 2, 2]) == pytest.approx(np.sqrt(2) / 2)
    # Turning by pi gives the same rectangle; width and height swap at pi/2.
    assert rect_iou([3, 1, 0.3, 8, 3], [3, 1, 0.3 + np.pi, 8, 3]) == pytest.approx(1.0)
    assert rect_iou([0, 0, 0, 8, 3], [0, 0, np.pi / 2, 3, 8]) == pytest.approx(1.0)


def test_iou_matches_rasterised_masks():
    rng = np.random.default_rng(0)
    for _ in range(25):
        a = np.array([*rng.uniform(-5, 5, 2), rng.uniform(-np.pi, np.pi), *rng.uniform(2, 20, 2)])
        b = a + np.array([*rng.normal(0, 3, 2), rng.normal(0, 0.6), *rng.normal(0, 2, 2)])
        b[3:] = np.abs(b[3:]) + 1
        assert rect_iou(a, b) == pytest.approx(_raster_iou(a, b), abs=0.01)


def test_angle_difference_wraps_mod_pi():
    assert angle_difference(0.1, np.pi + 0.1) == pytest.approx(0.0)
    assert angle_difference(np.deg2rad(80), np.deg2rad(-80)) == pytest.approx(np.deg2rad(20))
    assert angle_difference(0.0, np.pi / 2) == pytest.approx(np.pi / 2)


def test_success_rule_thresholds():
    gt = np.array([[50, 50, 0.0, 20, 10]])
    assert grasp_success(np.array([50, 50, np.deg2rad(29), 20, 10]), gt)
    assert not grasp_success(np.array([50, 50, np.deg2rad(31), 20, 10]), gt)
    assert grasp_success(np.array([50, 50, np.pi, 20, 10]), gt)  # half a turn is the same grasp
    # IoU just above and below 0.25 by sliding along the width: IoU = (20-d)/(20+d).
    assert grasp_success(np.array([61.5, 50, 0.0, 20, 10]), gt)  # 0.268
    assert not grasp_success(np.array([62.5, 50, 0.0, 20, 10]), gt)  # 0.231
    # Any of several ground truths counts.
    two = np.array([[0, 0, 1.0, 5, 5], [50, 50, 0.0, 20, 10]])
    assert grasp_success(np.array([50, 50, 0.1, 20, 10]), two)


def test_seen_unseen_and_harmonic_mean():
    out = seen_unseen([True, False, True, True], ["seen", "seen", "unseen", "unseen"])
    assert out["S"] == 0.5 and out["U"] == 1.0
    assert out["H"] == pytest.approx(harmonic_mean(0.5, 1.0)) == pytest.approx(2 / 3)
    assert harmonic_mean(0.0, 0.0) == 0.0
