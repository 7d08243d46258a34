"""Whether a uniform soup of a teacher run's branches scores better than the branches alone.

    python benchmarks/branch_soup.py --branches .cache/runs/teacher-v28-branchA/ckpt-019.json \
        .cache/runs/teacher-v28-branchB/ckpt-019.json --split test --threads 2

A model soup (Wortsman et al., 2022) averages the weights of networks fine-tuned from one start,
which works while they stay in one basin of the loss (linear mode connectivity, Frankle et al.,
2020). Here the start is a plain run's checkpoint part-way through (``train-teacher --reseed
EPOCH SEED --branch-from CKPT``): every branch shares the run's first epochs step for step and
then sees the scenes in its own order. Two runs of one recipe from another seed, or from the same
seed on another CPU, ended in different basins (their soup scored test H 0.368), and two
seeds differ by 0.07 to 0.10 in U: the soup asks whether averaging the late part of that spread
gives one network, one [CLS] for the students, that reads unseen names better.

Scored on the split, top-1 rectangles: ``branches``, each branch's last checkpoint as trained;
``first_bn``, the first branch with its BatchNorm statistics recomputed over the train split
(which separates that effect from the averaging); ``soup``, the mean of all branches' weights,
statistics recomputed the same way; with ``--pairs`` also the soup of every pair. Prints JSON.
Three branches of the shipped recipe from epoch 10 differed by 0.018 in U and their soup scored
about their mean (test H 0.451). Both results: ``benchmarks/TEACHER-EXPERIMENTS.md``.
"""

from __future__ import annotations

import argparse
import itertools
import json
from pathlib import Path

import torch

from s2g_bench.data.dataset import GraspDataset
from s2g_bench.train.evaluate import evaluate_model
from s2g_bench.train.policy import load_teacher
from s2g_bench.train.swa import average_weights, recompute_batchnorm


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--branches", nargs="+", required=True, help="the branches' checkpoint JSONs")
    ap.add_argument("--data", default=None, help="dataset folder (default: the first branch's)")
    ap.add_argument("--split", default="test", choices=["val", "test"])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--pairs", action="store_true", help="also score the soup of every pair")
    args = ap.parse_args()
    if len(args.branches) < 2:
        raise SystemExit("a soup needs two or more --branches")
    torch.set_num_threads(args.threads)
    paths = [Path(p) for p in args.branches]
    records = [json.loads(p.read_text()) for p in paths]
    members = [load_teacher(p) for p in paths]
    model = members[0]  # scored as trained, then with its statistics recomputed, then the soups
    for path, member in zip(paths[1:], members[1:], strict=True):
        if member.cfg != model.cfg:
            raise SystemExit(f"{path}: another architecture than {paths[0]}; no soup")
    # Copies: the soups load into the first branch's own tensors.
    weights = [{k: v.clone() for k, v in m.state_dict().items()} for m in members]
    train_cfg = records[0]["train_config"]
    data = args.data or train_cfg["data"]
    cfg = model.cfg
    train = GraspDataset(
        data, "train", cfg.crop, cfg.map_scale, train_cfg["train_limit"], cfg.depth
    )
    split = GraspDataset(data, args.split, cfg.crop, cfg.map_scale, depth=cfg.depth)
    batch = train_cfg["batch_size"]
    result = {
        "split": args.split,
        "branched_from": [r.get("branched_from") for r in records],
        "branches": {},
    }
    for path, member in zip(paths, members, strict=True):
        result["branches"][str(path)] = evaluate_model(member, split)["aggregated"]
    recompute_batchnorm(model, train, batch)
    result["first_bn"] = evaluate_model(model, split)["aggregated"]

    def soup(members: list[int]) -> dict:
        model.load_state_dict(average_weights([weights[i] for i in members]))
        recompute_batchnorm(model, train, batch)
        return evaluate_model(model, split)["aggregated"]

    result["soup"] = soup(list(range(len(paths))))
    if args.pairs and len(paths) > 2:
        result["pairs"] = {
            f"{i},{j}": soup([i, j]) for i, j in itertools.combinations(range(len(paths)), 2)
        }
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
