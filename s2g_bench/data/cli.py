"""``s2g-bench generate``: render the grasp dataset (see :mod:`s2g_bench.data.generate`)."""

from __future__ import annotations

import argparse
import json
import time


def _cmd_generate(args: argparse.Namespace) -> int:
    from s2g_bench.data.generate import generate, sized_config

    cfg = sized_config(
        args.size,
        args.train_samples,
        samples_per_shard=args.shard_size,
        seed=args.seed,
    )
    t0 = time.time()
    manifest = generate(args.out, cfg, progress=not args.quiet)
    print(
        json.dumps(
            {
                "out": str(args.out),
                "counts": manifest["counts"],
                "seconds": round(time.time() - t0, 1),
            }
        )
    )
    return 0


def add_subcommands(sub: argparse._SubParsersAction) -> None:
    """Adds ``generate`` to the ``s2g-bench`` parser."""
    from s2g_bench.paths import default_dataset_dir

    p = sub.add_parser("generate", help="render the Grasp-Anything-style dataset (resumable)")
    p.add_argument(
        "--out",
        default=str(default_dataset_dir()),
        help="dataset folder (rerun with the same arguments to resume)",
    )
    p.add_argument("--size", type=int, default=15000, help="samples in all (80/6.7/13.3%% split)")
    p.add_argument(
        "--train-samples",
        type=int,
        default=None,
        help="train samples instead of 80%% of --size (val and test stay those of --size)",
    )
    p.add_argument("--shard-size", type=int, default=500, help="samples a shard")
    p.add_argument("--seed", type=int, default=0, help="data seed (0-8999)")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_generate)
