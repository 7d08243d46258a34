"""Whether averaging a teacher run's last checkpoints (SWA's reading) helps it on a split.

    python benchmarks/checkpoint_average.py --run .cache/runs/teacher-v4-mask --last 5 \
        --split test --threads 2 --soup teacher

Stochastic weight averaging (Izmailov et al., 2018) averages the weights of the checkpoints at
the end of a run and recomputes the BatchNorm statistics for the averaged weights with one pass
over the run's train samples in train mode (cumulative means, no gradients). The run's trajectory is
untouched, so the comparison with its last checkpoint is paired: the same seed, data and steps.
Scored on the split, top-1 rectangles: ``last`` (the last checkpoint as trained, the weights
``--export`` ships), ``last_bn`` (its BatchNorm statistics recomputed the same way, which
separates that effect from the averaging) and ``average`` (the mean of the last ``--last``
checkpoints' weights, statistics recomputed). ``--soup POLICY`` also scores ``soup``: the
mean of the last checkpoint's weights and a shipped policy's of the same architecture
(a uniform model soup, Wortsman et al., 2022), statistics recomputed. Prints JSON.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import torch

from s2g_bench.data.dataset import GraspDataset
from s2g_bench.train.checkpoint import model_weights, read_checkpoint
from s2g_bench.train.evaluate import evaluate_model
from s2g_bench.train.policy import load_teacher
from s2g_bench.train.swa import average_weights, recompute_batchnorm


def checkpoint_weights(json_path: Path) -> dict[str, torch.Tensor]:
    """A checkpoint's model tensors, hash-checked."""
    return model_weights(read_checkpoint(json_path)[1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", required=True, help="a train-teacher run folder")
    ap.add_argument("--last", type=int, default=5, help="checkpoints averaged, the last ones")
    ap.add_argument("--data", default=None, help="dataset folder (default: the run's)")
    ap.add_argument("--split", default="test", choices=["val", "test"])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--soup", default=None, help="a policy whose weights to average with the last")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    paths = sorted(Path(args.run).glob("ckpt-*.json"))
    if len(paths) < args.last or args.last < 1:
        raise SystemExit(f"{args.run} holds {len(paths)} checkpoints; --last {args.last}")
    paths = paths[-args.last :]
    train_cfg = json.loads(paths[-1].read_text())["train_config"]
    data = args.data or train_cfg["data"]
    model = load_teacher(paths[-1])
    cfg = model.cfg
    limit = train_cfg["train_limit"]  # the samples the run trained on
    train = GraspDataset(data, "train", cfg.crop, cfg.map_scale, limit, depth=cfg.depth)
    split = GraspDataset(data, args.split, cfg.crop, cfg.map_scale, depth=cfg.depth)
    batch = train_cfg["batch_size"]
    result = {"run": args.run, "split": args.split, "averaged": [p.name for p in paths]}
    result["last"] = evaluate_model(model, split)["aggregated"]
    recompute_batchnorm(model, train, batch)
    result["last_bn"] = evaluate_model(model, split)["aggregated"]
    model.load_state_dict(average_weights([checkpoint_weights(p) for p in paths]))
    recompute_batchnorm(model, train, batch)
    result["average"] = evaluate_model(model, split)["aggregated"]
    if args.soup:
        other = load_teacher(args.soup).state_dict()
        model.load_state_dict(average_weights([other, checkpoint_weights(paths[-1])]))
        recompute_batchnorm(model, train, batch)
        result["soup"] = {"with": args.soup, **evaluate_model(model, split)["aggregated"]}
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
