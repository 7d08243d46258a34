"""``s2g-bench generate`` (see :mod:`s2g_bench.data.generate`) and ``s2g-bench verify``
(see :mod:`s2g_bench.data.verify`)."""

from __future__ import annotations

import argparse
import json
import time

from s2g_bench.argtypes import ensure_output_dir, int_range, output_dir, positive_int


def _cmd_generate(args: argparse.Namespace) -> int:
    from s2g_bench.data.generate import generate, sized_config

    cfg = sized_config(
        args.size,
        args.train_samples,
        samples_per_shard=args.shard_size,
        seed=args.seed,
    )
    ensure_output_dir(args.out)
    t0 = time.time()
    manifest = generate(
        args.out,
        cfg,
        progress=not args.quiet,
        backend=args.backend,
        ray_address=args.ray_address,
    )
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


def _cmd_verify(args: argparse.Namespace) -> int:
    from s2g_bench.data.verify import verify_dataset

    t0 = time.time()
    report = verify_dataset(args.folder)
    print(json.dumps({"ok": True, **report, "seconds": round(time.time() - t0, 1)}))
    return 0


def add_subcommands(sub: argparse._SubParsersAction) -> None:
    """Adds ``generate`` and ``verify`` to the ``s2g-bench`` parser."""
    from s2g_bench.paths import default_dataset_dir

    p = sub.add_parser("generate", help="render the Grasp-Anything-style dataset (resumable)")
    p.add_argument(
        "--out",
        type=output_dir,
        default=str(default_dataset_dir()),
        help="dataset folder (rerun with the same arguments to resume)",
    )
    p.add_argument(
        "--size", type=positive_int, default=15000, help="samples in all (80/6.7/13.3%% split)"
    )
    p.add_argument(
        "--train-samples",
        type=positive_int,
        default=None,
        help="train samples instead of 80%% of --size (val and test stay those of --size)",
    )
    p.add_argument("--shard-size", type=int_range(1, 9999), default=500, help="samples a shard")
    p.add_argument("--seed", type=int_range(0, 8999), default=0, help="data seed (0-8999)")
    p.add_argument(
        "--backend",
        choices=["local", "ray"],
        default="local",
        help="make the shards here, or as Ray tasks (the 'ray' extra)",
    )
    p.add_argument(
        "--ray-address",
        default=None,
        metavar="ADDR",
        help="the Ray cluster to run on (--backend ray; default: start a local Ray)",
    )
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_generate)

    p = sub.add_parser(
        "verify",
        help="check a dataset fully: every shard's sha256, its arrays and the counts",
    )
    p.add_argument(
        "folder", nargs="?", default=str(default_dataset_dir()), help="dataset folder (generate)"
    )
    p.set_defaults(func=_cmd_verify)
