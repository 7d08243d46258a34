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
  category, on another object of an unseen one, or off the objects (``table``). With
  ``--mark CATEGORY ...`` also ``marked``, those on an object of the marked categories, beside
  ``marked_distractors``, the marked share of the objects other than the target in the same
  samples' scenes (``--mark-unnamed K SEED``: the K categories that
  ``train-teacher --unnamed-categories K --seed SEED`` never names).

Prints JSON (``--out`` also writes it; ``metrics`` holds S, U and H); ``--by-category`` adds
the per-category rows.

``--gate-with TEACHER`` also multiplies each network's quality map by ``sigmoid`` of that
teacher's target-mask logits for the same text: with ``--policy teacher-nolang --gate-with
teacher`` it scores maps the words never touched, placed by the teacher's selection (what a
language-free grasp path gated by a language-driven mask could reach with this selection).

``--average`` scores the mean of the ``--policy`` teachers' maps as one teacher's (each fed the
input it reads, RGB or RGB-D, and the same text): an exploratory check, since no policy uses an
average and the students distil one teacher's [CLS]. A teacher is a policy name or folder, or a
training checkpoint's JSON (``.cache/runs/RUN/ckpt-019.json``).

``--each-path`` also scores each image path of a two-stream teacher alone (its own maps, with
the teacher's [CLS]), as ``NAME/rgbd`` (``NAME/rgb0`` for a teacher of two RGB paths) and
``NAME/rgb``.
"""

from __future__ import annotations

import json
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch
from language_controls import object_under, selection_and_geometry
from teacher_args import split_for, teacher_parser

from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.grasp.maps import maps_to_image_rects
from s2g_bench.grasp.metrics import grasp_success, seen_unseen
from s2g_bench.sim.objects.library import category_info
from s2g_bench.sim.objects.oddments import ODDMENT
from s2g_bench.train.policy import load_teacher
from s2g_bench.train.unnamed_categories import unnamed_categories


@torch.no_grad()
def breakdown(
    model, ds: GraspDataset, by_category: bool = False, gate=None, marked: frozenset = frozenset()
) -> dict:
    """The figures of the module docstring for one teacher on ``ds`` (``gate``: the teacher
    whose target mask gates its quality, or None; ``marked``: the categories ``--mark``
    names)."""
    top1 = np.zeros((len(ds), 5), np.float32)
    oracle = top1.copy()
    for batch in make_loader(ds, 32, seed=None):
        idx = batch["index"].numpy()
        tokens, mask = model.text_tokens(batch["instructions"])
        maps = model(batch["images"], tokens, mask, image_index=batch["image_index"])["maps"]
        if gate is not None:
            g_tokens, g_mask = gate.text_tokens(batch["instructions"])  # the words, always
            logits = gate(batch["images"], g_tokens, g_mask, image_index=batch["image_index"])
            maps[:, 0] *= torch.sigmoid(logits["mask"])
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
                "on_marked": under != s["object"] and _category(ds, s, under) in marked,
                "marked_share": _marked_share(ds, s, marked),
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
        if "none" in landed:  # datasets with oddments
            entry["missed_to"]["oddment"] = landed.count("none")
        if marked:
            entry["missed_to"]["marked"] = sum(r["on_marked"] for r in mine)
            entry["missed_to"]["marked_distractors"] = float(
                np.sum([r["marked_share"][0] for r in mine])
                / max(1, np.sum([r["marked_share"][1] for r in mine]))
            )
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


class MapAverage:
    """The mean of ``teachers``' maps, called like one :class:`Teacher` on RGB-D dataset images
    (each RGB teacher gets the RGB channels back as uint8) or on RGB ones."""

    def __init__(self, teachers: list) -> None:
        # One token sequence feeds them all, so they must make the same of a text.
        key = [
            (t.cfg.crop, t.cfg.height_ratio, t.cfg.use_language, t.cfg.sentence_query)
            for t in teachers
        ]
        if len(set(key)) > 1:
            raise SystemExit(
                "--average: the teachers must share crop, jaw height, language and query tokens"
            )
        self.teachers = teachers
        # The first one's config, reading RGB-D when any of them does.
        self.cfg = replace(teachers[0].cfg, depth=any(t.cfg.depth for t in teachers))

    def text_tokens(self, texts: list[str]) -> tuple[torch.Tensor, torch.Tensor]:
        return self.teachers[0].text_tokens(texts)

    def __call__(self, images, tokens, mask, image_index=None) -> dict[str, torch.Tensor]:
        maps = []
        for t in self.teachers:
            x = images
            if not t.cfg.depth and images.shape[1] == 4:
                x = (images[:, :3] * 255.0).round().to(torch.uint8)  # exactly the stored RGB
            maps.append(t(x, tokens, mask, image_index=image_index)["maps"])
        return {"maps": torch.stack(maps).mean(0)}


class OnePath:
    """One image path of a two-stream teacher, called like a :class:`Teacher`: its own maps
    (path 0 the first, RGB-D with ``depth``; path 1 RGB), with the teacher's [CLS] (one fusion's
    over both paths, or with ``fusion_per_path`` each path's own half)."""

    def __init__(self, teacher, path: int) -> None:
        self.teacher, self.path, self.cfg = teacher, path, teacher.cfg

    def text_tokens(self, texts: list[str]) -> tuple[torch.Tensor, torch.Tensor]:
        return self.teacher.text_tokens(texts)

    def __call__(self, images, tokens, mask, image_index=None) -> dict[str, torch.Tensor]:
        out = self.teacher(images, tokens, mask, image_index=image_index)
        return {"maps": out["path_maps"][self.path]}


def _category(ds: GraspDataset, sample: dict, under: int) -> str | None:
    """The category of object ``under`` of the sample's scene, None off its objects."""
    objects = ds.scene_objects[sample["scene"]]
    return objects[under] if 0 <= under < len(objects) else None


def _landed(ds: GraspDataset, sample: dict, under: int) -> str:
    """``"seen"`` or ``"unseen"``, the split of the object's category under the centre,
    ``"none"`` on an oddment (a train scene's object of no category), or ``"table"`` off the
    scene's objects."""
    category = _category(ds, sample, under)
    if category is None:
        return "table"
    return "none" if category == ODDMENT else category_info(category).split


def _marked_share(ds: GraspDataset, sample: dict, marked: frozenset) -> tuple[int, int]:
    """(marked, all) objects of the sample's scene other than its target."""
    others = [c for k, c in enumerate(ds.scene_objects[sample["scene"]]) if k != sample["object"]]
    return sum(c in marked for c in others), len(others)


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
    ap.add_argument("--gate-with", default=None, help="a teacher whose target mask gates each")
    ap.add_argument("--average", action="store_true", help="score the mean of their maps")
    ap.add_argument("--each-path", action="store_true", help="also each path of two-stream ones")
    ap.add_argument("--out", default=None, help="also write the JSON here")
    ap.add_argument("--mark", nargs="+", default=[], help="count misses on these categories")
    ap.add_argument(
        "--mark-unnamed",
        nargs=2,
        type=int,
        metavar=("K", "SEED"),
        help="mark the categories train-teacher --unnamed-categories K --seed SEED never names",
    )
    args = ap.parse_args()
    marked = set(args.mark)
    if args.mark_unnamed:
        marked |= set(unnamed_categories(*args.mark_unnamed))
    for name in marked:
        category_info(name)  # an unknown name fails here, naming the known ones
    torch.set_num_threads(args.threads)
    gate = load_teacher(args.gate_with).eval() if args.gate_with else None
    if gate is not None and not gate.cfg.mask_head:
        raise SystemExit(f"--gate-with {args.gate_with}: that teacher has no mask head")
    result = {"split": args.split, "gate_with": args.gate_with, "marked": sorted(marked)}
    models = {name: load_teacher(name) for name in args.policy}
    if args.average:
        models = {"average": MapAverage(list(models.values()))}
    if args.each_path:
        for name, model in list(models.items()):
            if getattr(model.cfg, "two_stream", False):
                first = "rgbd" if model.cfg.depth else "rgb0"
                models[f"{name}/{first}"] = OnePath(model, 0)
                models[f"{name}/rgb"] = OnePath(model, 1)
    for name, model in models.items():
        result[name] = breakdown(
            model, split_for(model, args), args.by_category, gate, frozenset(marked)
        )
    text = json.dumps(result, indent=1)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")


if __name__ == "__main__":
    main()
