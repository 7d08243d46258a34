"""Proof that the teacher uses the words (issue 4, item 5).

    python benchmarks/language_controls.py --teacher teacher --nolang teacher-nolang --update-card

On test scenes with 3 or more objects, for every sample:
- ``named``: the teacher's top-1 grasp for the target's own instruction, scored by the metric;
  ``named_by_split`` splits its failures into selection (centre not on the named object) and
  geometry (success when it is), for seen and unseen categories;
- ``nolang``: the no-language ablation (same network and training, fed the empty text);
- ``swapped``: the same image with the instruction of *another* object of the scene (the next
  sample of that scene): ``on_other_object`` is the share of predicted centres on that object's
  pixels (segmentation mask), ``other_success`` the metric against its rectangles and
  ``on_original_object`` the share that stayed on the first target. The pairs cycle through
  a scene's samples, so each swapped prediction is the named prediction of the other sample
  (same image, same text) and ``on_other_object`` equals ``named_on_target_object``.

Targets: seen ``named`` success at least twice the ablation's; ``on_other_object`` above 0.5.
Results print as JSON; ``--update-card`` stores them in both policies' ``card.json`` (and
README), ``--out`` writes them to a file.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
import torch

from s2g_bench.data.dataset import GraspDataset
from s2g_bench.grasp.metrics import grasp_success, seen_unseen
from s2g_bench.train.evaluate import predict_split


def object_under(ds: GraspDataset, rect: np.ndarray, scene: int) -> int:
    """The segmentation id under ``rect``'s centre: an object of ``scene``, or -1 off them."""
    u = int(np.clip(np.floor(rect[0]), 0, ds.masks.shape[2] - 1))
    v = int(np.clip(np.floor(rect[1]), 0, ds.masks.shape[1] - 1))
    return int(ds.masks[scene, v, u])


def on_object(ds: GraspDataset, rect: np.ndarray, scene: int, obj: int) -> bool:
    return object_under(ds, rect, scene) == obj


def selection_and_geometry(ok: list[bool], on: list[bool], splits: list[str]) -> dict:
    """Per category split: how often the grasp's centre is on the named object (selection) and
    how often it succeeds when it is (the rectangle's geometry)."""
    out = {}
    for split in ("seen", "unseen"):
        rows = [(o, t) for o, t, s in zip(ok, on, splits, strict=True) if s == split]
        hits = [o for o, t in rows if t]
        out[split] = {
            "samples": len(rows),
            "on_target_object": float(np.mean([t for _, t in rows])) if rows else None,
            "success_when_on_target": float(np.mean(hits)) if hits else None,
        }
    return out


def language_controls(teacher, nolang, ds: GraspDataset, min_objects: int = 3) -> dict[str, Any]:
    """The three controls on ``ds``'s scenes with at least ``min_objects`` objects."""
    keep = [i for i, s in enumerate(ds.samples) if len(ds.scene_objects[s["scene"]]) >= min_objects]
    by_scene: dict[int, list[int]] = {}
    for i in keep:
        by_scene.setdefault(ds.samples[i]["scene"], []).append(i)
    other = {}
    for group in by_scene.values():
        for k, i in enumerate(group):
            if len(group) > 1:
                other[i] = group[(k + 1) % len(group)]
    texts = [s["instruction"] for s in ds.samples]
    swapped_texts = [texts[other.get(i, i)] for i in range(len(ds))]
    pred = predict_split(teacher, ds, indices=keep)
    pred_nolang = predict_split(nolang, ds, indices=keep) if nolang is not None else None
    pred_swap = predict_split(teacher, ds, instructions=swapped_texts, indices=keep)
    splits = [ds.samples[i]["category_split"] for i in keep]
    named = [grasp_success(pred[i], ds.target_rects(i)) for i in keep]
    on_target = [
        on_object(ds, pred[i], ds.samples[i]["scene"], ds.samples[i]["object"]) for i in keep
    ]
    out: dict[str, Any] = {
        "min_objects": min_objects,
        "samples": len(keep),
        "named": seen_unseen(named, splits),
        "named_on_target_object": float(np.mean(on_target)),
        "named_by_split": selection_and_geometry(named, on_target, splits),
    }
    if pred_nolang is not None:
        ok = [grasp_success(pred_nolang[i], ds.target_rects(i)) for i in keep]
        out["nolang"] = seen_unseen(ok, splits)
        out["seen_ratio_named_over_nolang"] = (
            out["named"]["S"] / out["nolang"]["S"] if out["nolang"]["S"] > 0 else None
        )
    pairs = [(i, j) for i, j in other.items()]
    on_other = [
        on_object(ds, pred_swap[i], ds.samples[j]["scene"], ds.samples[j]["object"])
        for i, j in pairs
    ]
    on_orig = [
        on_object(ds, pred_swap[i], ds.samples[i]["scene"], ds.samples[i]["object"])
        for i, j in pairs
    ]
    other_ok = [grasp_success(pred_swap[i], ds.target_rects(j)) for i, j in pairs]
    out["swapped"] = {
        "pairs": len(pairs),
        "on_other_object": float(np.mean(on_other)),
        "on_original_object": float(np.mean(on_orig)),
        "other_success": float(np.mean(other_ok)),
    }
    return out


def main() -> None:
    from s2g_bench.data.dataset import load_data_config  # noqa: F401  (fails early w/o data)
    from s2g_bench.paths import default_dataset_dir
    from s2g_bench.train.policy import load_teacher, policy_path, update_card

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--teacher", default="teacher")
    parser.add_argument("--nolang", default="teacher-nolang")
    parser.add_argument("--data", default=str(default_dataset_dir()))
    parser.add_argument("--split", default="test")
    parser.add_argument("--min-objects", type=int, default=3)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--out", default=None)
    parser.add_argument("--update-card", action="store_true")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    teacher = load_teacher(args.teacher)
    nolang = load_teacher(args.nolang) if args.nolang else None
    cfg = teacher.cfg
    ds = GraspDataset(args.data, args.split, cfg.crop, cfg.map_scale)
    result = language_controls(teacher, nolang, ds, args.min_objects)
    result["command"] = (
        f"python benchmarks/language_controls.py --teacher {args.teacher} --nolang {args.nolang} "
        f"--split {args.split} --min-objects {args.min_objects} --threads {args.threads}"
    )
    print(json.dumps(result, indent=1))
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    if args.update_card:
        for name in (args.teacher, args.nolang):
            if name:
                update_card(policy_path(name), {"language_controls": result})


if __name__ == "__main__":
    main()
