"""The grasp-detection metric of Grasp-Anything++ and LGD.

A predicted rectangle succeeds when some ground-truth rectangle of the target has an angle
within 30 degrees of it (modulo pi: a grasp turned half a turn is the same grasp) and an
intersection over union above 0.25. S is the success rate over samples whose target category is
seen in training, U over unseen ones, H their harmonic mean.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from s2g_bench.grasp import rectangle

IOU_THRESHOLD = 0.25
ANGLE_THRESHOLD = np.deg2rad(30.0)


def angle_difference(a: np.ndarray | float, b: np.ndarray | float) -> np.ndarray:
    """Absolute angle difference modulo pi, in [0, pi/2], radians."""
    d = np.abs(np.asarray(a, np.float64) - np.asarray(b, np.float64)) % np.pi
    return np.minimum(d, np.pi - d)


def _clip(subject: list[np.ndarray], a: np.ndarray, b: np.ndarray) -> list[np.ndarray]:
    """Sutherland-Hodgman: the part of polygon ``subject`` left of the directed edge a -> b."""

    def side(p: np.ndarray) -> float:
        return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])

    out: list[np.ndarray] = []
    for i, cur in enumerate(subject):
        prev = subject[i - 1]
        s_cur, s_prev = side(cur), side(prev)
        if s_cur >= 0:
            if s_prev < 0:
                out.append(prev + (cur - prev) * (s_prev / (s_prev - s_cur)))
            out.append(cur)
        elif s_prev >= 0:
            out.append(prev + (cur - prev) * (s_prev / (s_prev - s_cur)))
    return out


def _area(poly: Sequence[np.ndarray] | np.ndarray) -> float:
    if len(poly) < 3:
        return 0.0
    p = np.asarray(poly)
    return 0.5 * abs(
        float(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1)))
    )


def _oriented(poly: np.ndarray) -> np.ndarray:
    """Counter-clockwise in the (x, y) plane, the orientation :func:`_clip` expects."""
    signed = np.dot(poly[:, 0], np.roll(poly[:, 1], -1)) - np.dot(
        poly[:, 1], np.roll(poly[:, 0], -1)
    )
    return poly if signed > 0 else poly[::-1]


def rect_iou(a: np.ndarray, b: np.ndarray) -> float:
    """Intersection over union of two ``[cx, cy, angle, width, height]`` rectangles."""
    pa = _oriented(rectangle.corners(np.asarray(a, np.float64)))
    pb = _oriented(rectangle.corners(np.asarray(b, np.float64)))
    inter: list[np.ndarray] = list(pa)
    for i in range(4):
        if not inter:
            break
        inter = _clip(inter, pb[i], pb[(i + 1) % 4])
    area_i = _area(inter)
    union = _area(pa) + _area(pb) - area_i
    return area_i / union if union > 0 else 0.0


def grasp_success(pred: np.ndarray, gts: np.ndarray) -> bool:
    """Whether the top-1 rectangle ``pred`` (5,) matches any of ``gts`` (K, 5)."""
    pred = np.asarray(pred, np.float64)
    gts = np.asarray(gts, np.float64).reshape(-1, 5)
    for gt in gts:
        if (
            angle_difference(pred[2], gt[2]) <= ANGLE_THRESHOLD
            and rect_iou(pred, gt) > IOU_THRESHOLD
        ):
            return True
    return False


def harmonic_mean(s: float, u: float) -> float:
    """H = 2SU / (S + U), 0 when both are 0."""
    return 2 * s * u / (s + u) if s + u > 0 else 0.0


def seen_unseen(
    successes: Sequence[bool] | np.ndarray, splits: Sequence[str]
) -> dict[str, float | int]:
    """S, U, H and the counts, from per-sample successes and their categories' splits."""
    ok = np.asarray(successes, bool)
    split = np.asarray(splits)
    seen, unseen = ok[split == "seen"], ok[split == "unseen"]
    s = float(seen.mean()) if seen.size else float("nan")
    u = float(unseen.mean()) if unseen.size else float("nan")
    h = harmonic_mean(s, u) if seen.size and unseen.size else float("nan")
    return {"S": s, "U": u, "H": h, "n_seen": int(seen.size), "n_unseen": int(unseen.size)}


def success_rates(successes: Sequence[bool], splits: Sequence[str]) -> dict[str, float | int]:
    """:func:`seen_unseen` and ``success``, the rate over every sample (NaN for none)."""
    ok = np.asarray(successes, bool)
    return {**seen_unseen(ok, splits), "success": float(ok.mean()) if ok.size else float("nan")}
