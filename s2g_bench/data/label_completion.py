"""Grasp labels completed between an object's annotated proposals, in image pixels.

The world annotates a part with a few proposals: evenly spaced along a handle or body, all
closing across the segment (``Builder.grasps_along``), or around a rim, roll or ring at a phase
drawn per instance, closing radially (``Builder.grasps_around``). A grasp of the part midway
between two neighbouring proposals holds the object about as often as the proposals do
(``benchmarks/label_density.py`` at commit fc18e0a executes both on the humanoid), while the metric's IoU > 0.25
rule rejects most of those midway grasps. :func:`complete_labels` adds rectangles between
neighbours so that the labels cover the part. The dataset's stored rectangles stay as they are.
"""

from __future__ import annotations

import numpy as np

from s2g_bench.grasp.metrics import angle_difference
from s2g_bench.grasp.rectangle import opening_direction, wrap_angle

ALONG_TOL = np.radians(5.0)  # one segment's proposals share their closing angle
LINE_TOL = 3.0  # px: how far a segment's centres may stray from one line, and a ring's
# opening lines from one point (RMS)
MAX_GAP = 60.0  # px: neighbours further apart are not interpolated
STEPS = 4  # a completed gap holds STEPS - 1 new rectangles


def ring_centre(rects: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares meeting point (2,) of rectangles' opening lines, and the RMS distance
    (px) of the lines from it."""
    d = opening_direction(rects[:, 2])
    normal = np.stack([-d[:, 1], d[:, 0]], axis=1)
    p = np.asarray(rects[:, :2], np.float64)
    c, *_ = np.linalg.lstsq(normal, (normal * p).sum(axis=1), rcond=None)
    rms = float(np.sqrt(np.mean(((p - c) * normal).sum(axis=1) ** 2)))
    return c, rms


def _classify(rects: np.ndarray, tol: float) -> tuple[str, np.ndarray | None]:
    """:func:`part_kind` of ``rects`` (K, 5) float64, and for ``around`` the ring's centre."""
    if len(rects) < 3:
        return "other", None
    if all(angle_difference(r[2], rects[0, 2]) <= ALONG_TOL for r in rects):
        opening = opening_direction(rects[0, 2])
        off = (rects[:, :2] - rects[:, :2].mean(axis=0)) @ opening  # across the segment
        return ("along" if np.abs(off).max() <= tol else "other"), None
    centre, rms = ring_centre(rects)
    radii = np.hypot(*(rects[:, :2] - centre).T)
    return ("around", centre) if rms <= tol and radii.min() > tol else ("other", None)


def part_kind(rects: np.ndarray, tol: float = LINE_TOL) -> str:
    """How one part's proposals (K, 5) lie: ``"along"`` (three or more with one closing angle,
    their centres on one line across it), ``"around"`` (three or more away from one point, at
    which their opening lines meet), or ``"other"`` (several angles about one centre among
    them).

    Both need three proposals: ``grasps_along`` and ``grasps_around`` make three or more, while
    two single grasps of one part are often on two separate pieces (a headphone's ear cups, a
    pot's two handles), and the grasp midway between them is on neither.
    """
    return _classify(np.asarray(rects, np.float64).reshape(-1, 5), tol)[0]


def _neighbours(rects: np.ndarray, kind: str, centre: np.ndarray | None) -> list[tuple[int, int]]:
    """Index pairs of neighbouring proposals of a part of ``kind`` (``centre``: a ring's)."""
    if kind == "along":
        jaw = opening_direction(rects[0, 2]) @ np.array([[0.0, -1.0], [1.0, 0.0]])
        order = np.argsort(rects[:, :2] @ jaw)
        return list(zip(order[:-1], order[1:], strict=True))
    assert centre is not None  # "around": _classify returns the ring's centre with it
    polar = np.arctan2(rects[:, 1] - centre[1], rects[:, 0] - centre[0])
    order = np.argsort(polar)
    return [
        (i, j)
        for i, j in zip(order, np.roll(order, -1), strict=True)
        if 0 < (polar[j] - polar[i]) % (2 * np.pi) <= np.pi
    ]


def between(a: np.ndarray, b: np.ndarray, f: float, kind: str, centre=None) -> np.ndarray:
    """The rectangle (5,) a fraction ``f`` of the way from proposal ``a`` to its neighbour
    ``b`` of a part of ``kind``: along the segment (``a``'s angle), or along the ring's arc
    about ``centre``, closing radially."""
    out = (1.0 - f) * a + f * b  # centre, width and jaw height
    if kind == "along":
        out[2] = a[2]
        return out
    out[2] = wrap_angle(a[2] + f * wrap_angle(b[2] - a[2]))  # the shorter turn, mod pi
    oa, ob = a[:2] - centre, b[:2] - centre
    pa, pb = np.arctan2(oa[1], oa[0]), np.arctan2(ob[1], ob[0])
    phi = pa + f * ((pb - pa) % (2 * np.pi))
    r = (1.0 - f) * np.hypot(*oa) + f * np.hypot(*ob)
    out[:2] = centre + r * np.array([np.cos(phi), np.sin(phi)])
    return out


def complete_part(
    rects: np.ndarray, steps: int = STEPS, tol: float = LINE_TOL, max_gap: float = MAX_GAP
) -> tuple[str, np.ndarray]:
    """One part's kind and the rectangles (M, 5) at fractions ``1/steps ... (steps-1)/steps``
    between each two neighbouring proposals no more than ``max_gap`` px apart (``steps`` 2:
    the midpoints). ``"other"`` parts get none."""
    rects = np.asarray(rects, np.float64).reshape(-1, 5)
    kind, centre = _classify(rects, tol)
    if kind == "other" or steps < 2:
        return kind, np.zeros((0, 5))
    pairs = _neighbours(rects, kind, centre)
    out = [
        between(rects[i], rects[j], k / steps, kind, centre)
        for i, j in pairs
        if np.hypot(*(rects[j, :2] - rects[i, :2])) <= max_gap
        for k in range(1, steps)
    ]
    return kind, np.array(out, np.float64).reshape(-1, 5)


def complete_labels(
    rects: np.ndarray, parts: list[str], steps: int = STEPS
) -> tuple[np.ndarray, list[str]]:
    """An object's rectangles (K, 5) and their parts, followed by each part's completion."""
    rects = np.asarray(rects, np.float32).reshape(-1, 5)
    labels = np.asarray(parts, dtype=object)
    out, out_parts = [rects], list(parts)
    for part in dict.fromkeys(parts):
        _, extra = complete_part(rects[labels == part], steps)
        out.append(extra.astype(np.float32))
        out_parts += [part] * len(extra)
    return np.concatenate(out), out_parts
