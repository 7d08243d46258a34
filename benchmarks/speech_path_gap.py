"""Where a student loses to its teacher: the image branch or the speech path.

    python benchmarks/speech_path_gap.py --policy speech2grasp --split test --threads 2

On every sample of the split (clean image, clean speech of the training voice) it scores four
top-1 grasps with the metric: the teacher on the true text; the student's own image branch
(DWT stem, fine-tuned first stages) with the teacher's text path (MiniLM tokens through the
frozen fusion); the student's decoder on its image features with the teacher's own [CLS] (the
target of ``train-student --map-kd-weight``); and the student as shipped (its [CLS] from
speech). The first two differ by the image branch, the second and the last by the [CLS] alone. It then bins the samples by the cosine between
the student's [CLS] and the text [CLS] on the student's image features, and counts in each bin
the samples the speech path loses (right with the text, wrong with speech) and gains, and the
same per target category. Prints JSON.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import torch
from torch.nn import functional as F

from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.grasp.maps import maps_to_image_rects
from s2g_bench.grasp.metrics import grasp_success, seen_unseen
from s2g_bench.paths import default_dataset_dir
from s2g_bench.student.evaluate import sample_tokens
from s2g_bench.student.policy import load_student
from s2g_bench.train.policy import load_teacher, policy_path

COS_BINS = (0.0, 0.95, 0.98, 0.99, 0.995, 1.01)


def by_category(ds: GraspDataset, success: dict[str, np.ndarray], cos: np.ndarray) -> list:
    """Per target category: samples, success of the teacher on the text, of the text path and
    of speech, mean cosine; sorted by what speech loses to the text path, worst first."""
    groups: dict[tuple[str, str], list[int]] = {}
    for i, s in enumerate(ds.samples):
        groups.setdefault((s["category_split"], s["target"]), []).append(i)
    rows = [
        {
            "category": name,
            "split": split,
            "samples": len(ids),
            "teacher": round(float(success["teacher"][ids].mean()), 3),
            "student_image_text": round(float(success["student_image_text"][ids].mean()), 3),
            "student": round(float(success["student"][ids].mean()), 3),
            "cos_mean": round(float(cos[ids].mean()), 4),
        }
        for (split, name), ids in groups.items()
    ]
    return sorted(rows, key=lambda r: r["student"] - r["student_image_text"])


@torch.no_grad()
def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", default="speech2grasp")
    ap.add_argument("--data", default=None, help="dataset folder (default: the full dataset)")
    ap.add_argument("--split", default="test")
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    student = load_student(args.policy).eval()
    card = json.loads((policy_path(args.policy) / "card.json").read_text())
    teacher = load_teacher(card["teacher"]).eval()
    data = args.data or default_dataset_dir()
    ds = GraspDataset(data, args.split, teacher.cfg.crop, teacher.cfg.map_scale, args.limit)
    tokens = sample_tokens(student, ds)
    n = len(ds)
    cos = np.zeros(n)
    success = {
        k: np.zeros(n, bool)
        for k in ("teacher", "student_image_text", "student_image_teacher_cls", "student")
    }
    for batch in make_loader(ds, 32, seed=None):
        idx, image_index = batch["index"], batch["image_index"]
        text, mask = teacher.text_tokens(batch["instructions"])
        t_feats = [f[image_index] for f in teacher.encode_image(batch["images"])]
        s_feats = [f[image_index] for f in student.encode_image(batch["images"])]
        text_cls = student.encode_cls(s_feats, text, mask)
        speech_cls = student.speech_cls(s_feats, tokens[idx])
        cos[idx.numpy()] = F.cosine_similarity(speech_cls, text_cls, dim=-1).numpy()
        t_cls = teacher.encode_cls(t_feats, text, mask)
        maps = {
            "teacher": teacher.decode(t_feats, t_cls),
            "student_image_text": student.decode(s_feats, text_cls),
            # the map-distillation target (train-student --map-kd-weight)
            "student_image_teacher_cls": student.decode(s_feats, t_cls),
            "student": student.decode(s_feats, speech_cls),
        }
        for name, m in maps.items():
            rects = maps_to_image_rects(m.numpy(), teacher.cfg)
            for j, i in enumerate(idx.numpy()):
                success[name][i] = grasp_success(rects[j], ds.target_rects(i))
    splits = [s["category_split"] for s in ds.samples]
    lost = success["student_image_text"] & ~success["student"]
    gained = success["student"] & ~success["student_image_text"]
    bins = []
    for lo, hi in zip(COS_BINS[:-1], COS_BINS[1:], strict=True):
        m = (cos >= lo) & (cos < hi)
        bins.append(
            {
                "cos": [lo, min(hi, 1.0)],
                "samples": int(m.sum()),
                "lost": int(lost[m].sum()),
                "gained": int(gained[m].sum()),
            }
        )
    result = {
        "policy": args.policy,
        "split": args.split,
        "samples": n,
        **{
            k: {a: round(float(b), 4) for a, b in seen_unseen(list(v), splits).items()}
            for k, v in success.items()
        },
        "lost": int(lost.sum()),
        "gained": int(gained.sum()),
        "by_cosine": bins,
        "by_category": by_category(ds, success, cos),
    }
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
