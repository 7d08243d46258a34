"""Whether horizontal-flip test-time augmentation would help the teacher or a student.

    python benchmarks/flip_tta.py --policy speech2grasp --split test --threads 2

On every sample of the split (clean image; the true text for the teacher, clean speech of the
training voice for the student) it scores the top-1 grasp of the maps as shipped and of the
mean of those maps and the maps of the mirrored image, mirrored back (sin 2theta negated; the
commands never name sides, and ``train-teacher --hflip`` trains on mirrored scenes). Not used
by any policy: it doubles the network's cost. Prints JSON.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import torch
from teacher_args import top1_metrics

from s2g_bench.data.augment import mirror_grasp_maps, mirror_images
from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.grasp.maps import maps_to_image_rects
from s2g_bench.paths import default_dataset_dir
from s2g_bench.student.evaluate import sample_tokens
from s2g_bench.student.policy import load_student
from s2g_bench.train.policy import load_teacher, policy_path


@torch.no_grad()
def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--policy", default="speech2grasp", help="a student, or a teacher (name or folder)"
    )
    ap.add_argument("--data", default=None, help="dataset folder (default: the full dataset)")
    ap.add_argument("--split", default="test")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    card = json.loads((policy_path(args.policy) / "card.json").read_text())
    is_teacher = card.get("kind") != "student"  # teacher cards carry no kind
    model = load_teacher(args.policy) if is_teacher else load_student(args.policy)
    model.eval()
    data = args.data or default_dataset_dir()
    ds = GraspDataset(data, args.split, model.cfg.crop, model.cfg.map_scale)
    tokens = None if is_teacher else sample_tokens(model, ds)

    def maps(images: torch.Tensor, batch: dict) -> torch.Tensor:
        if tokens is None:
            text, mask = model.text_tokens(batch["instructions"])
            return model(images, text, mask, image_index=batch["image_index"])["maps"]
        speech = tokens[batch["index"]]
        return model.forward_speech(images, speech, batch["image_index"])["maps"]

    shipped = np.zeros((len(ds), 5), np.float32)
    flipped = shipped.copy()
    for batch in make_loader(ds, 32, seed=None):
        idx = batch["index"].numpy()
        m = maps(batch["images"], batch)
        every = np.ones(len(batch["images"]), bool)
        mirrored = maps(mirror_images(batch["images"], every, model.cfg.crop), batch)
        mean = 0.5 * (m + mirror_grasp_maps(mirrored, batch["image_index"], every))
        shipped[idx] = maps_to_image_rects(m.numpy(), model.cfg)
        flipped[idx] = maps_to_image_rects(mean.numpy(), model.cfg)
    result = {"policy": args.policy, "split": args.split, "shipped": top1_metrics(ds, shipped)}
    result["flip_mean"] = top1_metrics(ds, flipped)
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
