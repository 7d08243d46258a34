"""How much of a teacher's failure is the ground truth's spacing along a part.

    python benchmarks/ground_truth_density.py --policy teacher --split test

The objects' grasp annotations along a handle or body are a few proposals evenly spaced on a
segment (``Builder.grasps_along``: 3 or 4 on a wrench's handle), all closing across it. The
rectangles they project to are a jaw pad's height long along the segment (about 6-8 px) and
often 8-10 px apart, while a top-1 rectangle needs IoU > 0.25 with one of them, so a grasp on
the handle between two proposals can fail although any point of that segment is as good a grasp
as the annotated ones. This script scores the same top-1 grasps twice: against the dataset's
rectangles (the benchmark's metric) and against them plus rectangles interpolated between each
two of the same part whose angles agree within ``--angle-tol`` degrees, whose centres are at most
``--max-gap`` px apart, and whose offset runs along the jaw pads rather than the opening (the
proposals of one segment). Nothing is fitted; no figure of the benchmark uses the second set.
"""

from __future__ import annotations

import json

import numpy as np
import torch
from teacher_args import split_for, teacher_parser

from s2g_bench.grasp.metrics import angle_difference, grasp_success, seen_unseen
from s2g_bench.grasp.rectangle import opening_direction
from s2g_bench.train.evaluate import predict_split
from s2g_bench.train.policy import load_teacher


def along_part_rects(
    rects: np.ndarray,
    parts: list[str],
    max_gap: float = 20.0,
    angle_tol: float = 5.0,
    steps: int = 8,
) -> np.ndarray:
    """``rects`` (K, 5) plus ``steps - 1`` rectangles between each two of one segment.

    Two rectangles are of one segment when they are of the same part, their angles agree within
    ``angle_tol`` degrees, their centres are at most ``max_gap`` px apart and the offset between
    the centres is within 17 degrees of square to the opening direction. The interpolated ones
    take the first's angle and the linear blend of centres, openings and jaw heights.
    """
    out = [np.asarray(rects, np.float64)]
    labels = np.asarray(parts)
    for part in set(labels.tolist()):
        same = out[0][labels == part]
        for a in range(len(same)):
            for b in range(a + 1, len(same)):
                ra, rb = same[a], same[b]
                if np.degrees(angle_difference(ra[2], rb[2])) > angle_tol:
                    continue
                offset = rb[:2] - ra[:2]
                gap = float(np.hypot(*offset))
                if gap == 0.0 or gap > max_gap:
                    continue
                if abs(float(offset @ opening_direction(ra[2]))) / gap > 0.3:
                    continue
                for f in np.linspace(0.0, 1.0, steps + 1)[1:-1]:
                    mid = ra + f * (rb - ra)
                    mid[2] = ra[2]
                    out.append(mid[None])
    return np.concatenate(out).astype(np.float32)


def main() -> None:
    ap = teacher_parser(__doc__)
    ap.add_argument("--max-gap", type=float, default=20.0, help="px between two proposals")
    ap.add_argument("--angle-tol", type=float, default=5.0, help="degrees")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    result: dict = {"split": args.split, "max_gap": args.max_gap, "angle_tol": args.angle_tol}
    for name in args.policy:
        model = load_teacher(name)
        ds = split_for(model, args)
        top1 = predict_split(model, ds)
        splits, dataset_ok, along_ok, added = [], [], [], 0
        for i, s in enumerate(ds.samples):
            gts = ds.target_rects(i)
            dense = along_part_rects(
                gts, ds.object_parts[s["scene"]][s["object"]], args.max_gap, args.angle_tol
            )
            added += len(dense) - len(gts)
            splits.append(s["category_split"])
            dataset_ok.append(grasp_success(top1[i], gts))
            along_ok.append(grasp_success(top1[i], dense))
        result[name] = {
            "dataset_rectangles": seen_unseen(dataset_ok, splits),
            "with_interpolated_rectangles": seen_unseen(along_ok, splits),
            "interpolated_per_sample": added / len(ds),
        }
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
