"""Whether mutual exclusivity would help a teacher with unseen names: gate each grasp by how
much more the named text claims its pixels than the names the teacher was trained on.

    python benchmarks/name_competition.py --policy teacher --split test

Most of the shipped teacher's unseen misses land on a seen object (``teacher_breakdown.py``).
A child who hears a new word picks the object it has no name for; this script scores that rule
on the teacher's own target-mask logits, with nothing fitted. For each scene it also decodes one
instruction per seen category (``"grasp the <first spoken name>"``), and the named text ``w``'s
gate becomes ``sigmoid(L_w) * exp(L_w) / (exp(L_w) + sum_c exp(L_c))`` over those categories'
logits ``L_c``: on an object a seen name claims more strongly than ``w`` does, the grasp
fades. A seen target keeps about half its share (its own name is among the ``c``).

Scores the top-1 grasp with the teacher's gate and with this one, on every sample (clean image,
the true text), and for the unseen targets of scenes with 2 or more objects the share whose
object is the scene's least claimed one (the largest ``sigmoid(L_c)`` mean over an object's
pixels, smallest across objects). Not used by any policy: it costs one decoder pass per seen
category. Prints JSON.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import torch
from language_controls import on_object, selection_and_geometry

from s2g_bench.data.dataset import GraspDataset
from s2g_bench.grasp.maps import maps_to_image_rects
from s2g_bench.grasp.metrics import grasp_success, seen_unseen
from s2g_bench.paths import default_dataset_dir
from s2g_bench.sim.objects import load_categories
from s2g_bench.train.policy import load_teacher


def competition_gate(named: np.ndarray, known: np.ndarray) -> np.ndarray:
    """The gate of the module docstring, (h, w), from the named text's mask logits (h, w) and
    the seen names' (C, h, w)."""
    top = np.maximum(named, known.max(0))
    share = np.exp(named - top) / (np.exp(named - top) + np.exp(known - top).sum(0))
    return share / (1.0 + np.exp(-named))


def least_claimed(ds: GraspDataset, scene: int, known: np.ndarray) -> int:
    """The object of ``scene`` whose pixels the seen names' logits (C, h, w) claim least."""
    claims = []
    for j in range(len(ds.scene_objects[scene])):
        pixels = ds.object_mask(scene, j)
        claims.append(
            (1 / (1 + np.exp(-known[:, pixels]))).mean(1).max() if pixels.any() else np.inf
        )
    return int(np.argmin(claims))


@torch.no_grad()
def score(model, ds: GraspDataset) -> dict:
    """The figures of the module docstring for one teacher on ``ds``."""
    seen = [c for c in load_categories() if c.split == "seen"]
    names = [f"grasp the {c.spoken_names[0]}" for c in seen]
    by_scene: dict[int, list[int]] = {}
    for i, s in enumerate(ds.samples):
        by_scene.setdefault(s["scene"], []).append(i)
    rows = []
    for scene, samples in by_scene.items():
        tokens, mask = model.text_tokens([ds.samples[i]["instruction"] for i in samples] + names)
        image = torch.from_numpy(ds.rgb[scene]).permute(2, 0, 1)[None]
        out = model(image, tokens, mask, image_index=torch.zeros(len(tokens), dtype=torch.long))
        maps, logits = out["maps"].numpy(), out["mask"].numpy()
        known = logits[len(samples) :]
        gated = maps[: len(samples)].copy()
        for k in range(len(samples)):
            gated[k, 0] *= competition_gate(logits[k], known)
        plain_rects = maps_to_image_rects(maps[: len(samples)], model.cfg)
        gated_rects = maps_to_image_rects(gated, model.cfg)
        least = least_claimed(ds, scene, known)
        for k, i in enumerate(samples):
            s, gts = ds.samples[i], ds.target_rects(i)
            rows.append(
                {
                    "split": s["category_split"],
                    "plain": grasp_success(plain_rects[k], gts),
                    "plain_on": on_object(ds, plain_rects[k], scene, s["object"]),
                    "gated": grasp_success(gated_rects[k], gts),
                    "gated_on": on_object(ds, gated_rects[k], scene, s["object"]),
                    "multi": len(ds.scene_objects[scene]) > 1,
                    "least_claimed": least == s["object"],
                }
            )
    splits = [r["split"] for r in rows]
    unseen_multi = [r for r in rows if r["split"] == "unseen" and r["multi"]]
    rules = {
        rule: {
            "metrics": seen_unseen([r[key] for r in rows], splits),
            **selection_and_geometry(
                [r[key] for r in rows], [r[key + "_on"] for r in rows], splits
            ),
        }
        for rule, key in (("teacher_gate", "plain"), ("competition_gate", "gated"))
    }
    return {
        **rules,
        "unseen_target_least_claimed": {
            "samples": len(unseen_multi),
            "share": float(np.mean([r["least_claimed"] for r in unseen_multi])),
        },
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", default="teacher", help="a teacher with a mask head")
    ap.add_argument("--data", default=None, help="dataset folder (default: the full dataset)")
    ap.add_argument("--split", default="test", choices=["train", "val", "test"])
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    model = load_teacher(args.policy).eval()
    if not model.cfg.mask_head:
        raise SystemExit(f"{args.policy} has no mask head to compete with")
    ds = GraspDataset(
        args.data or default_dataset_dir(), args.split, model.cfg.crop, model.cfg.map_scale
    )
    print(json.dumps({"policy": args.policy, "split": args.split, **score(model, ds)}, indent=1))


if __name__ == "__main__":
    main()
