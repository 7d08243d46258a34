"""Averaging the maps of several teachers: S / U / H, selection and geometry of the average.

    python benchmarks/teacher_ensemble.py --policy teacher \\
        .cache/runs/teacher-v6-rgbd/ckpt-019.json --split test

Each teacher gets the input it reads (RGB, or RGB-D with ``depth``) and the same text; the four
maps (the quality already gated by each one's target mask) are averaged and decoded as one
teacher's. A teacher is a policy name or folder, or a training checkpoint's JSON. Prints
:func:`teacher_breakdown.breakdown`'s JSON for the average (``--out`` also writes it). An
exploratory check: no policy uses an average, and the students distil one teacher's [CLS].
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import torch
from teacher_breakdown import breakdown

from s2g_bench.data.dataset import GraspDataset
from s2g_bench.models.teacher import Teacher, TeacherConfig
from s2g_bench.paths import default_dataset_dir
from s2g_bench.train.checkpoint import load_checkpoint
from s2g_bench.train.policy import load_teacher


def load_any(spec: str) -> Teacher:
    """A teacher from a policy name or folder, or from a checkpoint JSON of a training run."""
    if spec.endswith(".json"):
        record = json.loads(Path(spec).read_text())
        model = Teacher(TeacherConfig.from_json(record["train_config"]["model"]))
        load_checkpoint(Path(spec), model)
        return model.eval()
    return load_teacher(spec).eval()


class MapAverage:
    """The mean of ``teachers``' maps, called like a :class:`Teacher` on RGB-D dataset images
    (each RGB teacher gets the RGB channels back as uint8) or on RGB ones."""

    def __init__(self, teachers: list[Teacher]) -> None:
        first = teachers[0].cfg
        for t in teachers[1:]:
            c = t.cfg
            if (c.crop, c.height_ratio, c.use_language) != (
                first.crop,
                first.height_ratio,
                first.use_language,
            ):
                raise SystemExit("the teachers must share crop, jaw height and use of language")
        self.teachers, self.cfg = teachers, first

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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", nargs="+", required=True, help="teachers to average")
    ap.add_argument("--data", default=None, help="dataset folder (default: the default dataset)")
    ap.add_argument("--split", default="test", choices=["train", "val", "test"])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=None, help="also write the JSON here")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    average = MapAverage([load_any(p) for p in args.policy])
    depth = any(t.cfg.depth for t in average.teachers)
    cfg = average.cfg
    data = args.data or default_dataset_dir()
    ds = GraspDataset(data, args.split, cfg.crop, cfg.map_scale, depth=depth)
    result = {"split": args.split, "policies": args.policy, "average": breakdown(average, ds)}
    text = json.dumps(result, indent=1)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")


if __name__ == "__main__":
    main()
