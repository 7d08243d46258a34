"""The DWT front end's wavelet shrinkage: is it the identity on clean renders, and which setting?

Prints (1) the largest HH noise level over every clean image of the train, val and test splits
(0 means the shrinkage leaves them unchanged bit for bit), and (2) the shipped student's success
on the validation split under no, mild and severe camera noise for each (threshold, LL levels)
setting, the same weights throughout (shrinkage has none).

    python benchmarks/dwt_shrinkage.py --settings 0,0 3,1 3,2 3,3
"""

from __future__ import annotations

import argparse
from dataclasses import replace


def main() -> None:
    import torch

    from s2g_bench.data.dataset import GraspDataset, make_loader
    from s2g_bench.models.teacher import Teacher
    from s2g_bench.paths import default_dataset_dir
    from s2g_bench.student.dwt import haar_subbands, noise_sigma
    from s2g_bench.student.evaluate import evaluate_student, sample_tokens
    from s2g_bench.student.policy import load_student

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=str(default_dataset_dir()))
    parser.add_argument("--policy", default="speech2grasp")
    parser.add_argument("--split", default="val")
    parser.add_argument("--limit", type=int, default=300)
    parser.add_argument("--settings", nargs="+", default=["0,0", "3,1", "3,2", "3,3"])
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    student = load_student(args.policy)
    crop, scale = student.cfg.crop, student.cfg.map_scale

    for split in ("train", "val", "test"):
        ds = GraspDataset(args.data, split, crop, scale)
        worst = 0.0
        for batch in make_loader(ds, 64, seed=None):
            hh = haar_subbands(Teacher.preprocess(student, batch["images"]), ("HH",))  # RGB crop
            worst = max(worst, float(noise_sigma(hh).max()))
        print(f"{split}: {len(ds.samples)} samples, largest HH noise level {worst:g}")

    ds = GraspDataset(args.data, args.split, crop, scale, args.limit)
    tokens = sample_tokens(student, ds)
    base = student.student_cfg
    print(
        f"\n{args.split} success, {len(ds)} samples | threshold | LL levels | none | mild | severe"
    )
    for setting in args.settings:
        threshold, levels = (float(v) for v in setting.split(","))
        student.student_cfg = replace(
            base, shrink_threshold=threshold, shrink_ll_levels=int(levels)
        )
        cells = [
            evaluate_student(student, ds, camera_noise=n, tokens=tokens)["aggregated"]["success"]
            for n in ("none", "mild", "severe")
        ]
        print(f"| {threshold:g} | {int(levels)} | " + " | ".join(f"{c:.3f}" for c in cells) + " |")


if __name__ == "__main__":
    main()
