"""``s2g-bench evaluate``: run a benchmark suite from ``tasks/``.

Examples::

    s2g-bench evaluate --suite quick --out out/quick
    s2g-bench evaluate --suite robustness --voices joe espeak_us_m3 --conditions clean babble
    s2g-bench evaluate --suite paper --policies gt-oracle text-oracle --reruns 2 --workers 2
    s2g-bench evaluate --suite quick --policy-dir ../my-policy   # the suite's policies + mine

The main job (``s2g-bench main``) is the first of these.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from s2g_bench.argtypes import (
    ensure_output_dir,
    int_range,
    nonnegative_int,
    output_dir,
    positive_int,
    seed_int,
)
from s2g_bench.device import device_type

DEFAULT_OUT = "out"  # git-ignored


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from s2g_bench.bench.evaluate import evaluate_suite
    from s2g_bench.bench.suites import list_suites, load_suite
    from s2g_bench.policies.registry import add_policy_dir

    added = [add_policy_dir(folder) for folder in args.policy_dir or ()]

    if args.list:
        for name in list_suites():
            print(f"{name:14s} {load_suite(name).description}")
        return 0
    suite = load_suite(args.suite).override(
        reruns=args.reruns,
        policies=args.policies,
        voices=args.voices,
        acoustic=args.conditions,
        camera=args.camera_noise,
        seed=args.seed,
        items=args.items,
        episodes=args.episodes,
        batch_size=args.batch_size,
        device=args.device,
    )
    if added:  # run beside the suite's (or --policies') own
        suite = suite.override(policies=[*suite.policies, *added])
    out = Path(args.out or Path(DEFAULT_OUT) / suite.name)
    if args.resume:  # the unfinished run's own suite and folder
        from s2g_bench.bench.resume import SUITE_FLAGS, resumed_suite

        given = [f for f in SUITE_FLAGS if getattr(args, f) is not None]
        suite, out = resumed_suite(args.resume, given), Path(args.resume)
    ensure_output_dir(out, "results.json", "report.md")  # before the suite's work, not after
    results = evaluate_suite(
        suite,
        out,
        args.workers,
        args.record,
        progress=not args.quiet,
        backend=args.backend,
        ray_address=args.ray_address,
    )
    for row in results["aggregated"]:
        figures = " ".join(
            f"{k} {row[k]:.3f}" for k in ("S", "U", "H", "success") if row.get(k) is not None
        )
        print(f"{row['metric']:9s} {row['policy']:22s} {row['condition']:28s} {figures}")
    print(f"wrote {out / 'results.json'} and {out / 'report.md'}")
    return 0


def add_subcommands(sub: argparse._SubParsersAction) -> None:
    """Adds ``evaluate`` to the ``s2g-bench`` parser."""
    p = sub.add_parser("evaluate", help="run a benchmark suite (tasks/NAME.toml)")
    p.add_argument("--suite", default="quick", help="a suite in tasks/ or a .toml path")
    p.add_argument(
        "--out", type=output_dir, default=None, help=f"output folder (default {DEFAULT_OUT}/SUITE)"
    )
    p.add_argument(
        "--reruns", type=positive_int, default=None, help="re-runs (seeds); default the suite's"
    )
    p.add_argument("--policies", nargs="+", default=None, help="replace the suite's policies")
    p.add_argument(
        "--policy-dir",
        action="append",
        default=None,
        metavar="DIR",
        help="a policy folder (its card.json names its loader), run beside the others; repeatable",
    )
    p.add_argument(
        "--voices",
        nargs="+",
        default=None,
        help="replace the suite's voices (names or sets: training, unseen, user)",
    )
    p.add_argument(
        "--conditions",
        nargs="+",
        default=None,
        help="replace the suite's acoustic conditions (clean, stationary, ...)",
    )
    p.add_argument(
        "--camera-noise",
        nargs="+",
        default=None,
        choices=["none", "mild", "severe", "mild-255", "severe-255"],
        help="replace the suite's camera noise levels",
    )
    p.add_argument(
        "--workers", type=int_range(1, 256), default=2, help="worker processes (1: this one)"
    )
    p.add_argument(
        "--backend",
        choices=["local", "ray"],
        default="local",
        help="where the workers run: local processes, or Ray actors (the 'ray' extra)",
    )
    p.add_argument(
        "--ray-address",
        default=None,
        metavar="ADDR",
        help="the Ray cluster to run on (--backend ray; default: start a local Ray)",
    )
    p.add_argument(
        "--resume",
        default=None,
        metavar="DIR",
        help="finish the killed run in DIR, with the suite it was started with",
    )
    p.add_argument(
        "--record",
        type=nonnegative_int,
        default=0,
        metavar="N",
        help="record the first N execution episodes of each policy to Rerun",
    )
    p.add_argument("--seed", type=seed_int, default=None, help="replace the suite's seed")
    p.add_argument(
        "--items",
        type=nonnegative_int,
        default=None,
        help="replace detection.items (0: no detection)",
    )
    p.add_argument(
        "--episodes",
        type=nonnegative_int,
        default=None,
        help="replace execution.episodes (per object split; 0: no execution)",
    )
    p.add_argument(
        "--batch-size",
        type=positive_int,
        default=None,
        help="replace detection.batch_size: items a policy scores a call (1: one at a time)",
    )
    p.add_argument(
        "--device",
        type=device_type,
        default=None,
        metavar="{auto,cpu,cuda}",
        help="where the networks run (default: the suite's, cpu); auto: cuda when available",
    )
    p.add_argument("--list", action="store_true", help="list the suites and exit")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=_cmd_evaluate)
