"""Scoring top-1 rectangles on a dataset split: one row per item and S / U / H.

Every detection score goes through :func:`score_detections`: a teacher's (``eval-teacher``,
:func:`~s2g_bench.train.evaluate.evaluate_model`), a student's (``eval-student``,
:func:`~s2g_bench.student.evaluate.evaluate_student`) and the benchmark's detection metric
(:func:`~s2g_bench.bench.detection.run_detection`), so the three give the same rows and figures
for the same rectangles. A rectangle succeeds by :func:`~s2g_bench.grasp.metrics.grasp_success`
against every ground-truth rectangle of the item's target; a miss is ``wrong_object`` when it
would succeed on another object of the scene, else ``missed``.

A row (``per_item``, the schema every caller extends): ``item`` (the sample's index in the
split), ``scene_seed``, ``target`` (its category), ``target_part`` (the named part, or ``""``),
``category_split`` (``"seen"`` or ``"unseen"``), ``instruction``, ``n_objects`` (in the scene),
``rect`` (the rectangle, ``[cx, cy, angle, width, height]``, 3 decimals), ``success`` and
``failure_reason`` (``""`` on success). ``aggregated``: S, U, H, ``n_seen``, ``n_unseen`` and
``success`` (:func:`~s2g_bench.grasp.metrics.success_rates`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from s2g_bench.errors import ConfigError
from s2g_bench.grasp.metrics import grasp_success, success_rates

if TYPE_CHECKING:
    from s2g_bench.data.dataset import GraspDataset


def score_item(ds: GraspDataset, i: int, rect: np.ndarray) -> dict[str, Any]:
    """The row of sample ``i`` of ``ds`` for the predicted ``rect`` (5,), image pixels."""
    s = ds.samples[i]
    ok = grasp_success(rect, ds.target_rects(i))
    others = [r for k, r in enumerate(ds.object_rects[s["scene"]]) if k != s["object"]]
    wrong = not ok and any(grasp_success(rect, r) for r in others if len(r))
    return {
        "item": int(i),
        "scene_seed": int(ds.scene_seeds[s["scene"]]),
        "target": s["target"],
        "target_part": s["target_part"],
        "category_split": s["category_split"],
        "instruction": s["instruction"],
        "n_objects": len(ds.scene_objects[s["scene"]]),
        "rect": [round(float(v), 3) for v in rect],
        "success": bool(ok),
        "failure_reason": "" if ok else ("wrong_object" if wrong else "missed"),
    }


def score_detections(
    preds: np.ndarray, ds: GraspDataset, items: Sequence[int] | None = None
) -> dict[str, Any]:
    """Rows and S / U / H of top-1 rectangles on ``ds``.

    Args:
        preds: (N, 5) ``[cx, cy, angle, width, height]``, image pixels, one per item.
        ds: The split the items index.
        items: The sample of each row of ``preds`` (repeats allowed: one sample under several
            conditions or policies); None: every sample of ``ds`` in order.

    Returns:
        ``{"per_item": [row, ...], "aggregated": {"S", "U", "H", "n_seen", "n_unseen",
        "success"}}``, rows in the order of ``preds``.
    """
    items = list(range(len(ds))) if items is None else list(items)
    preds = np.asarray(preds, np.float32).reshape(-1, 5)
    if len(preds) != len(items):
        raise ConfigError(f"{len(preds)} rectangles for {len(items)} items; expected one each")
    rows = [score_item(ds, i, rect) for i, rect in zip(items, preds, strict=True)]
    ok = [r["success"] for r in rows]
    return {"per_item": rows, "aggregated": success_rates(ok, [r["category_split"] for r in rows])}
