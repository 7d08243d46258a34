"""The teacher reading every command through the span of its training commands' token features.

    python benchmarks/text_subspace.py --policy teacher --split test

A linear layer's gradient on an input ``x`` is an outer product with ``x``, so the weights the
fusion applies to directions of MiniLM's 384-wide token space that no training token reaches
train little, and read what their initial values make of them. A name the teacher never learnt
has a part of its tokens in such directions; seen names, by construction, hardly any. This
script measures that part and what it does to the teacher's grasps: the train split's real
tokens (every token of every distinct training command) give a mean and principal directions,
and each command's tokens are replaced by their projection onto the ``k`` leading directions,
for the smallest ``k`` keeping each ``--keep`` share of the tokens' variance (0.95 and 0.99,
fixed before the script was first run). Every command is projected, seen and unseen alike.
Prints, per category split, the share of the tokens' centred energy outside the span, the cosine
between the [CLS] of the projected and of the plain command, and S, U and H with and without.
"""

from __future__ import annotations

import json

import numpy as np
import torch
import torch.nn.functional as F
from teacher_args import split_for, teacher_parser, top1_metrics

from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.grasp.maps import maps_to_image_rects
from s2g_bench.paths import default_dataset_dir
from s2g_bench.train.policy import load_teacher


@torch.no_grad()
def token_basis(
    model, texts: list[str], batch: int = 256
) -> tuple[torch.Tensor, torch.Tensor, np.ndarray]:
    """Mean (384,), principal directions (384, 384) as columns and each one's variance share,
    over the real tokens of ``texts`` as ``model``'s fusion reads them (its ``text_tokens``)."""
    rows = []
    for i in range(0, len(texts), batch):
        tokens, mask = model.text_tokens(texts[i : i + batch])
        rows.append(tokens[mask.bool()])
    x = torch.cat(rows).double()
    mean = x.mean(0)
    _, s, vh = torch.linalg.svd(x - mean, full_matrices=False)
    share = (s**2 / (s**2).sum()).numpy()
    return mean.float(), vh.T.float(), share


def project(tokens: torch.Tensor, mean: torch.Tensor, basis: torch.Tensor) -> torch.Tensor:
    """Tokens (B, T, 384) onto ``mean`` plus the span of ``basis`` (384, k)."""
    c = tokens - mean
    return mean + (c @ basis) @ basis.T


@torch.no_grad()
def score(model, ds: GraspDataset, mean: torch.Tensor, basis: torch.Tensor) -> dict:
    """The split's outside-span energy, [CLS] cosines, and S, U, H plain and projected."""
    n = len(ds)
    plain, proj = np.zeros((n, 5), np.float32), np.zeros((n, 5), np.float32)
    outside, cos = np.zeros(n), np.zeros(n)
    for batch in make_loader(ds, 32, seed=None):
        idx = batch["index"].numpy()
        tokens, mask = model.text_tokens(batch["instructions"])
        projected = project(tokens, mean, basis)
        real = mask.bool()[..., None].float()
        energy = (((tokens - mean) * real) ** 2).sum((1, 2))
        outside[idx] = (((tokens - projected) * real) ** 2).sum((1, 2)) / energy
        a = model(batch["images"], tokens, mask, image_index=batch["image_index"])
        b = model(batch["images"], projected, mask, image_index=batch["image_index"])
        plain[idx] = maps_to_image_rects(a["maps"].numpy(), model.cfg)
        proj[idx] = maps_to_image_rects(b["maps"].numpy(), model.cfg)
        cos[idx] = F.cosine_similarity(a["cls"], b["cls"], dim=1).numpy()
    splits = np.array([s["category_split"] for s in ds.samples])
    result = {}
    for split in ("seen", "unseen"):
        on = splits == split
        if on.any():
            result[f"outside_energy_{split}"] = float(outside[on].mean())
            result[f"cls_cosine_{split}"] = float(cos[on].mean())
    result["teacher"], result["projected"] = top1_metrics(ds, plain), top1_metrics(ds, proj)
    return result


def main() -> None:
    ap = teacher_parser(__doc__, several=False)
    ap.add_argument("--keep", type=float, nargs="+", default=[0.95, 0.99])
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    model = load_teacher(args.policy)
    train = GraspDataset(args.data or default_dataset_dir(), "train")
    texts = sorted({s["instruction"] for s in train.samples})
    mean, directions, share = token_basis(model, texts)
    out = {"policy": args.policy, "split": args.split, "train_commands": len(texts)}
    ds = split_for(model, args)
    for keep in args.keep:
        k = int(np.searchsorted(np.cumsum(share), keep) + 1)
        out[f"keep_{keep}"] = {"k": k, **score(model, ds, mean, directions[:, :k])}
        print(json.dumps(out, indent=1), flush=True)


if __name__ == "__main__":
    main()
