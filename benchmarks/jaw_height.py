"""How a teacher's S / U / H depend on the predicted rectangle's jaw height.

    python benchmarks/jaw_height.py --policy teacher --split val --threads 2

The detector predicts a grasp's centre, angle and opening; the jaw height of its rectangle is a
convention, GR-ConvNet's half the opening (``TeacherConfig.height_ratio``), that no policy
executes (the env ignores it) but that the metric's IoU reads. The ground truth's jaw height is
the gripper's pads, 2 cm at every grasp (``JAW_HEIGHT`` in ``s2g_bench/sim/objects/builder.py``),
so in pixels it varies mostly with distance. This script scores the same top-1 grasps (centre,
angle, opening unchanged) with other heights: other shares of the opening, and a constant, the
median ground-truth height over the train split's rectangles. Prints JSON.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import torch
from flip_tta import scores

from s2g_bench.data.dataset import GraspDataset, load_data_config
from s2g_bench.data.generate import shard_names
from s2g_bench.paths import default_dataset_dir
from s2g_bench.train.evaluate import predict_split
from s2g_bench.train.policy import load_teacher

RATIOS = (0.3, 0.4, 0.5, 0.6, 0.8, 1.0)


def train_median_height(root) -> float:
    """Median jaw height (pixels) of every ground-truth rectangle in the train shards (read
    alone: the images are not loaded)."""
    heights = []
    for split, index, _ in shard_names(load_data_config(root)):
        if split == "train":
            with np.load(f"{root}/{split}-{index:04d}.npz") as z:
                heights.append(z["rects"][:, 4])
    return float(np.median(np.concatenate(heights)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", default="teacher", help="a teacher: name, folder or ckpt JSON")
    ap.add_argument("--split", default="val", choices=("val", "test"))
    ap.add_argument("--data", default=None, help="dataset folder (default: the shipped one)")
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    root = args.data or default_dataset_dir()
    model = load_teacher(args.policy)
    cfg = model.cfg
    ds = GraspDataset(root, args.split, cfg.crop, cfg.map_scale, depth=cfg.depth)
    median_height = train_median_height(root)
    preds = predict_split(model, ds)
    opening = preds[:, 3]  # pixels
    result = {"policy": args.policy, "split": args.split, "shipped_ratio": cfg.height_ratio}
    for ratio in RATIOS:
        rects = preds.copy()
        rects[:, 4] = opening * ratio
        result[f"ratio_{ratio}"] = scores(ds, rects)
    rects = preds.copy()
    rects[:, 4] = median_height
    result["train_median_height_px"] = round(median_height, 3)
    result["constant_median_height"] = scores(ds, rects)
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
