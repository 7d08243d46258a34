"""How far the fusions of a ``fusion_ensemble`` teacher agree, on seen names and on unseen ones.

    python benchmarks/fusion_members.py --policy .cache/runs/RUN/ckpt-019.json --split test

A teacher trained with ``--fusion-ensemble K`` injects the mean of K fusions' [CLS]. Each fusion
starts from its own initial weights, so on a name no training command holds each one reads
what its weights make of it; averaging is meant to steady that reading. Per category split this
prints the mean pairwise cosine between the members' [CLS] and the teacher's S, U and H, and, as
a diagnostic, the same metrics when the maps are decoded from one member's [CLS] alone (the
decoder was trained on the mean, so a member alone is off its training distribution).
"""

from __future__ import annotations

import itertools
import json

import numpy as np
import torch
import torch.nn.functional as F
from teacher_args import split_for, teacher_parser, top1_metrics

from s2g_bench.data.dataset import make_loader
from s2g_bench.errors import ConfigError
from s2g_bench.grasp.maps import maps_to_image_rects
from s2g_bench.train.policy import load_teacher


@torch.no_grad()
def score(model, ds) -> dict:
    """Members' agreement per split, and S, U, H of the mean and of each member alone."""
    fusions = model.fusions
    n, k = len(ds), len(fusions)
    rects = np.zeros((k + 1, n, 5), np.float32)
    agreement = np.zeros(n)
    for batch in make_loader(ds, 32, seed=None):
        idx = batch["index"].numpy()
        tokens, mask = model.text_tokens(batch["instructions"])
        feats = [f[batch["image_index"]] for f in model.encode_image(batch["images"])]
        members = [f(tokens, mask, feats[3]) for f in fusions]
        pairs = itertools.combinations(members, 2)
        agreement[idx] = np.mean([F.cosine_similarity(a, b, dim=1).numpy() for a, b in pairs], 0)
        for j, cls in enumerate([torch.stack(members).mean(0), *members]):
            rects[j, idx] = maps_to_image_rects(model.decode(feats, cls).numpy(), model.cfg)
    splits = np.array([s["category_split"] for s in ds.samples])
    out = {
        f"member_cosine_{split}": float(agreement[splits == split].mean())
        for split in ("seen", "unseen")
        if (splits == split).any()
    }
    out["teacher"] = top1_metrics(ds, rects[0])
    out["members_alone"] = [top1_metrics(ds, r) for r in rects[1:]]
    return out


def main() -> None:
    ap = teacher_parser(__doc__, several=False)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    model = load_teacher(args.policy)
    if model.cfg.fusion_ensemble < 2:
        raise ConfigError(f"{args.policy} has one fusion: train it with --fusion-ensemble K")
    result = {"policy": args.policy, "split": args.split, "fusions": model.cfg.fusion_ensemble}
    result.update(score(model, split_for(model, args)))
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
