"""The same maps decoded with less or more Gaussian smoothing before the quality peak is taken.

    python benchmarks/map_smoothing.py --policy teacher --split val

GR-ConvNet smooths its quality and angle maps with sigma 2 and its width map with sigma 1, in
pixels of maps the size of its input; the teacher's maps are half the crop's size, and its
decoding (:data:`~s2g_bench.grasp.maps.SMOOTHING`) keeps those sigmas in map pixels, twice
GR-ConvNet's in image pixels. This scores each teacher's top-1 grasps of one pass over the split
under every ``--settings`` entry, ``QUALITY,ANGLE,WIDTH`` sigmas in map pixels (0: none); the
defaults are the decoding's own, the quality sigma alone lowered step by step, and GR-ConvNet's
in image pixels (1, 1, 0.5). Prints S, U and H per setting.
"""

from __future__ import annotations

import json

import numpy as np
import torch
from teacher_args import split_for, teacher_parser, top1_metrics

from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.grasp.maps import maps_to_image_rects
from s2g_bench.train.policy import load_teacher

SETTINGS = ("2,2,1", "1.5,2,1", "1,2,1", "0.5,2,1", "0,2,1", "1,1,0.5")


@torch.no_grad()
def predicted_maps(model, ds: GraspDataset) -> np.ndarray:
    """(N, 4, h, w) the teacher's raw maps for every sample of ``ds`` (clean image, its text)."""
    out = None
    for batch in make_loader(ds, 32, seed=None):
        idx = batch["index"].numpy()
        tokens, mask = model.text_tokens(batch["instructions"])
        maps = model(batch["images"], tokens, mask, image_index=batch["image_index"])["maps"]
        if out is None:
            out = np.zeros((len(ds), *maps.shape[1:]), np.float32)
        out[idx] = maps.numpy()
    return out


def score(model, ds: GraspDataset, settings: list[tuple[float, float, float]]) -> dict:
    """S, U and H of the top-1 grasps under each smoothing, keyed ``"q,a,w"``."""
    maps = predicted_maps(model, ds)
    return {
        ",".join(f"{s:g}" for s in sigmas): top1_metrics(
            ds, maps_to_image_rects(maps, model.cfg, sigmas=sigmas)
        )
        for sigmas in settings
    }


def _setting(text: str) -> tuple[float, float, float]:
    values = tuple(float(v) for v in text.split(","))
    if len(values) != 3 or min(values) < 0:
        raise SystemExit(f"--settings: QUALITY,ANGLE,WIDTH sigmas >= 0, got {text!r}")
    return values  # type: ignore[return-value]


def main() -> None:
    ap = teacher_parser(__doc__)
    ap.set_defaults(split="val")
    ap.add_argument("--settings", nargs="+", default=list(SETTINGS), help="QUALITY,ANGLE,WIDTH")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    settings = [_setting(s) for s in args.settings]
    result: dict = {"split": args.split}
    for name in args.policy:
        model = load_teacher(name)
        model.eval()
        result[name] = score(model, split_for(model, args), settings)
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
