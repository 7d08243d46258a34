"""Grasp labels completed between a part's proposals: the geometry of each kind of part."""

import numpy as np

from s2g_bench.cli import main
from s2g_bench.data.label_completion import complete_labels, complete_part, ring_centre
from s2g_bench.grasp.metrics import angle_difference, grasp_success

H = np.pi / 2  # closing across a segment along the image's u axis


def _ring(centre, radius, phase, n, width=20.0, height=7.0):
    """Proposals around a circle in pixels (v down), opening radially."""
    t = phase + 2 * np.pi * np.arange(n) / n
    x, y = centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t)
    # opening_direction(a) = (cos a, -sin a) is radial at polar angle t for a = -t.
    angles = (-t + np.pi / 2) % np.pi - np.pi / 2
    return np.stack([x, y, angles, np.full(n, width), np.full(n, height)], axis=1), t


def test_along_a_segment_the_midpoints_keep_the_closing_angle():
    rects = np.array([[60, 50, H, 18, 7], [40, 50, H, 18, 7], [80, 50, H, 18, 7]], float)
    kind, mids = complete_part(rects, steps=2)
    assert kind == "along"
    np.testing.assert_allclose(mids[np.argsort(mids[:, 0]), :2], [[50, 50], [70, 50]])
    np.testing.assert_allclose(mids[:, 2:], [[H, 18, 7]] * 2)
    kind, quarters = complete_part(rects, steps=4)
    assert len(quarters) == 6
    np.testing.assert_allclose(sorted(quarters[:, 0]), [45, 50, 55, 65, 70, 75])


def test_around_a_ring_the_new_grasps_lie_on_it_and_close_radially():
    rects, t = _ring((100.0, 80.0), 30.0, 0.3, 5)
    centre, rms = ring_centre(rects)
    np.testing.assert_allclose(centre, [100, 80], atol=1e-6)
    assert rms < 1e-6
    kind, mids = complete_part(rects, steps=2, max_gap=100.0)
    assert kind == "around" and len(mids) == 5
    off = mids[:, :2] - centre
    np.testing.assert_allclose(np.hypot(off[:, 0], off[:, 1]), 30.0, atol=1e-6)
    polar = np.arctan2(off[:, 1], off[:, 0])
    expected = t + np.pi / 5
    got = np.sort(polar % (2 * np.pi))
    np.testing.assert_allclose(got, np.sort(expected % (2 * np.pi)), atol=1e-6)
    # Radial: the opening direction points from the centre to the grasp.
    for m, p in zip(mids, polar, strict=True):
        assert angle_difference(m[2], -p) < 1e-6


def test_parts_of_no_kind_and_far_neighbours_get_nothing():
    assert complete_part(np.array([[50, 50, 0.3, 20, 7]]))[1].shape == (0, 5)
    # Two grasps of one part, as on a headphone's two ear cups: nothing between them.
    cups = np.array([[30, 50, 0.0, 20, 7], [90, 50, 0.0, 20, 7]], float)
    assert complete_part(cups)[0] == "other"
    # One centre, several angles; parallel grasps off one line; lines meeting nowhere.
    centred = np.array([[50, 50, a, 20, 7] for a in (0.0, 1.0, 2.0)])
    parallel = np.array([[40, 50, H, 18, 7], [60, 58, H, 18, 7], [80, 50, H, 18, 7]])
    skewed = np.array([[50, 50, 0.0, 20, 7], [70, 60, 0.9, 20, 7], [20, 90, 0.2, 20, 7]])
    for rects in (centred, parallel, skewed):
        assert complete_part(rects)[0] == "other"
    far = np.array([[20, 50, H, 18, 7], [110, 50, H, 18, 7], [200, 50, H, 18, 7]], float)
    kind, mids = complete_part(far, max_gap=60.0)
    assert kind == "along" and len(mids) == 0


def test_completed_labels_keep_the_annotations_first_and_pass_a_grasp_between_them():
    handle = np.array([[40, 50, H, 18, 7], [60, 50, H, 18, 7], [80, 50, H, 18, 7]], np.float32)
    rim, _ = _ring((120.0, 60.0), 25.0, 0.1, 5)
    rects = np.concatenate([handle, rim.astype(np.float32)])
    parts = ["handle"] * 3 + ["rim"] * 5
    dense, dense_parts = complete_labels(rects, parts, steps=4)
    np.testing.assert_array_equal(dense[: len(rects)], rects)
    assert dense_parts[: len(parts)] == parts
    assert dense_parts.count("handle") == 3 + 2 * 3 and dense_parts.count("rim") == 5 + 5 * 3
    between = np.array([50, 50, H, 18, 7])
    assert not grasp_success(between, rects)
    assert grasp_success(between, dense)


def test_eval_teacher_refuses_to_store_completed_figures_on_the_card():
    assert main(["eval-teacher", "--update-card", "--completed-labels", "--quiet"]) == 2
