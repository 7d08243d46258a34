"""Where a teacher's success is lost: selection against geometry, per category split and
per category, and an oracle that knows the target's pixels.

    python benchmarks/teacher_breakdown.py --policy teacher teacher-nolang --split test

For every sample (clean image, the true text), beside the metric's success of the top-1 grasp:
- ``on_target_object``: the share of top-1 centres on the named object's pixels (selection);
  ``success_when_on_target``: the success of those (geometry);
- ``oracle_selection_success``: the success of the best grasp of the same maps inside the named
  object's mask (:meth:`~s2g_bench.data.dataset.GraspDataset.target_mask`), as if selection were
  perfect. For the no-language ablation this is the geometry of a grasp map the words never
  touched.

- ``on_target_misses``: of the top-1 grasps centred on the named object that fail, how many one
  change would turn into a success against some ground-truth rectangle: its centre moved to that
  rectangle's (``fixed_by_centre``), its angle set to that rectangle's (``fixed_by_angle``), or
  its opening and jaw height set to that rectangle's (``fixed_by_size``); and the median distance
  from its centre to the nearest rectangle's centre, image pixels, beside the median jaw height
  of those rectangles (between two equal rectangles, IoU > 0.25 allows an offset of under 0.6
  jaw heights in the direction the jaw height is measured, or 0.6 openings along the closing
  line).
- ``missed_to``: where the other top-1 centres land, as counts: on an object of a seen
  category, on another object of an unseen one, or off the objects (``table``).

Prints JSON (``--out`` also writes it; ``metrics`` holds S, U and H); ``--by-category`` adds
the per-category rows.

A teacher is a policy name or folder, or a
training checkpoint's JSON (``.cache/runs/RUN/ckpt-019.json``). Options that served the
experiments (gating by another teacher's mask, map averages, per-path scores, marked
categories) run at commit fc18e0a (``docs/experiments/teacher.md``).
"""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path

import numpy as np
import torch
from language_controls import object_under, selection_and_geometry
from teacher_args import split_for, teacher_parser

from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.grasp.maps import maps_to_image_rects
from s2g_bench.grasp.metrics import grasp_success, seen_unseen
from s2g_bench.sim.catalog import category_info
from s2g_bench.train.policy import load_teacher


@torch.no_grad()
def breakdown(model, ds: GraspDataset, by_category: bool = False) -> dict:
    """The figures of the module docstring for one teacher on ``ds``."""
    top1 = np.zeros((len(ds), 5), np.float32)
    oracle = top1.copy()
    for batch in make_loader(ds, 32, seed=None):
        idx = batch["index"].numpy()
        tokens, mask = model.text_tokens(batch["instructions"])
        maps = model(batch["images"], tokens, mask, image_index=batch["image_index"])["maps"]
        maps = maps.numpy()
        top1[idx] = maps_to_image_rects(maps, model.cfg)
        oracle[idx] = maps_to_image_rects(maps, model.cfg, within=batch["target_masks"].numpy())
    rows = []
    for i, s in enumerate(ds.samples):
        gts = ds.target_rects(i)
        under = object_under(ds, top1[i], s["scene"])
        rows.append(
            {
                "target": s["target"],
                "split": s["category_split"],
                "ok": grasp_success(top1[i], gts),
                "on": under == s["object"],
                "landed": _landed(ds, s, under),
                "oracle": grasp_success(oracle[i], gts),
                "miss": _miss_causes(top1[i], gts) if under == s["object"] else None,
            }
        )
    splits = [r["split"] for r in rows]
    out = selection_and_geometry([r["ok"] for r in rows], [r["on"] for r in rows], splits)
    for split, entry in out.items():
        mine = [r for r in rows if r["split"] == split]
        entry["success"] = _rate(mine, "ok")
        entry["oracle_selection_success"] = _rate(mine, "oracle")
        landed = [r["landed"] for r in mine if not r["on"]]
        entry["on_target_misses"] = _miss_summary(
            [r["miss"] for r in mine if r["on"] and not r["ok"]]
        )
        entry["missed_to"] = {k: landed.count(k) for k in ("seen", "unseen", "table")}
    result: dict = {"metrics": seen_unseen([r["ok"] for r in rows], splits), "by_split": out}
    if by_category:
        groups: dict[str, list[dict]] = defaultdict(list)
        for r in rows:
            groups[r["target"]].append(r)
        result["by_category"] = {
            name: {
                "split": g[0]["split"],
                "samples": len(g),
                "on_target_object": _rate(g, "on"),
                "success": _rate(g, "ok"),
                "oracle_selection_success": _rate(g, "oracle"),
            }
            for name, g in sorted(groups.items())
        }
    return result


def _category(ds: GraspDataset, sample: dict, under: int) -> str | None:
    """The category of object ``under`` of the sample's scene, None off its objects."""
    objects = ds.scene_objects[sample["scene"]]
    return objects[under] if 0 <= under < len(objects) else None


def _landed(ds: GraspDataset, sample: dict, under: int) -> str:
    """``"seen"`` or ``"unseen"``, the split of the object's category under the centre, or
    ``"table"`` off the scene's objects."""
    category = _category(ds, sample, under)
    return "table" if category is None else category_info(category).split


def _miss_causes(pred: np.ndarray, gts: np.ndarray) -> dict:
    """For a top-1 rectangle (5,) against the target's rectangles (K, 5): whether one change
    (centre, angle, or opening and jaw height, each taken from one ground-truth rectangle) would
    make it succeed, the distance from its centre to the nearest rectangle's (image pixels) and
    that rectangle's jaw height."""
    gts = np.asarray(gts, np.float64).reshape(-1, 5)
    fixed = {"centre": [0, 1], "angle": [2], "size": [3, 4]}
    out = {}
    for name, cols in fixed.items():
        out[name] = False
        for gt in gts:
            changed = np.asarray(pred, np.float64).copy()
            changed[cols] = gt[cols]
            if grasp_success(changed, gt[None]):
                out[name] = True
                break
    dist = np.hypot(gts[:, 0] - pred[0], gts[:, 1] - pred[1])
    out["distance"], out["jaw"] = float(dist.min()), float(gts[int(dist.argmin()), 4])
    return out


def _miss_summary(misses: list[dict]) -> dict:
    """Counts and medians of :func:`_miss_causes` over the failed on-target grasps."""
    out: dict = {"count": len(misses)}
    for name in ("centre", "angle", "size"):
        out[f"fixed_by_{name}"] = sum(m[name] for m in misses)
    for key, label in (("distance", "median_distance_px"), ("jaw", "median_jaw_px")):
        out[label] = float(np.median([m[key] for m in misses])) if misses else None
    return out


def _rate(rows: list[dict], key: str) -> float | None:
    """The share of ``rows`` whose ``key`` is true (None for no rows)."""
    return float(np.mean([r[key] for r in rows])) if rows else None


def main() -> None:
    ap = teacher_parser(__doc__)
    ap.add_argument("--by-category", action="store_true", help="add per-category rows")
    ap.add_argument("--out", default=None, help="also write the JSON here")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    result: dict = {"split": args.split}
    for name in args.policy:
        model = load_teacher(name)
        result[name] = breakdown(model, split_for(model, args), args.by_category)
    text = json.dumps(result, indent=1)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")


if __name__ == "__main__":
    main()
