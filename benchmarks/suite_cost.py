"""What a full suite costs here: a measured slice of each part, projected to the suite's size.

    python benchmarks/suite_cost.py --suite paper --items 8 --episodes 1
    python benchmarks/suite_cost.py --suite robustness --items 4 --episodes 1

A full `paper` or `robustness` run takes hours on a 2-core CPU, so this times one re-run of a
few items (detection alone) and of a few episodes a split (execution alone), each in a fresh
process with a cold speech cache (the dataset is shared, the clips are not: a fresh machine
synthesizes every clip), with the suite's policies and conditions. Each run's wall time is
split at its first row (``timed_run``): start-up, then the rows. Every detection item of every
re-run costs the same on average (each re-run speaks its commands anew), and so does every
episode, so the projection is

    start-up + (rows' time per item) x items x re-runs + (per episode) x episodes x splits x re-runs

with the start-up counted once (a full run starts its workers once for both parts).
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

from timed_run import timed_evaluate

from s2g_bench.bench.suites import Suite, load_suite
from s2g_bench.paths import cache_dir


def _cold_cache(root: Path, name: str) -> Path:
    """A cache folder with the machine's datasets and no speech."""
    cache = root / name
    cache.mkdir()
    (cache / "datasets").symlink_to(cache_dir() / "datasets")
    return cache


def _fmt(seconds: float) -> str:
    return f"{seconds / 3600:.1f} h" if seconds >= 3600 else f"{seconds / 60:.1f} min"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="paper")
    parser.add_argument("--items", type=int, default=8, help="detection items timed")
    parser.add_argument("--episodes", type=int, default=1, help="execution episodes a split timed")
    parser.add_argument("--workers", type=int, default=2, help="local worker processes")
    args = parser.parse_args()
    full = load_suite(args.suite)
    splits = len(full.execution.object_splits)
    parts: dict[str, tuple[Suite, int, int]] = {}
    if full.detection.items and args.items:
        parts["detection"] = (
            full.override(items=args.items, episodes=0, reruns=1),
            args.items,
            full.detection.items * full.reruns,
        )
    if full.execution.episodes and args.episodes:
        parts["execution"] = (
            full.override(items=0, episodes=args.episodes, reruns=1),
            args.episodes * splits,
            full.execution.episodes * splits * full.reruns,
        )
    print(
        f"suite {full.name}: {len(full.policies)} policies x {len(full.conditions)} conditions, "
        f"{full.reruns} re-runs; {args.workers} local workers; {os.cpu_count()} CPUs, "
        f"load average {os.getloadavg()[0]:.1f}",
        flush=True,
    )
    rows = len(full.policies) * len(full.conditions)
    print(
        "\n| part | timed | start-up s | rows' s | s a unit | full size | full rows | projected |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    total, start_up = 0.0, 0.0
    with tempfile.TemporaryDirectory(prefix="s2g-suite-cost-") as tmp:
        root = Path(tmp)
        for part, (suite, timed, size) in parts.items():
            cache = _cold_cache(root, f"cache-{part}")
            wall, start, _ = timed_evaluate("local", args.workers, suite, root / part, cache)
            each = (wall - start) / timed
            unit = "item" if part == "detection" else "episode"
            start_up = max(start_up, start)
            total += each * size
            print(
                f"| {part} | {timed} {unit}s x 1 re-run ({wall:.0f} s) | {start:.0f} "
                f"| {wall - start:.0f} | {each:.1f} | {size} {unit}s | {rows * size} "
                f"| {_fmt(start + each * size)} |",
                flush=True,
            )
    print(
        f"\nfull suite, projected: {_fmt(start_up + total)} with {args.workers} workers "
        f"(load average at the end {os.getloadavg()[0]:.1f})"
    )


if __name__ == "__main__":
    main()
