"""Paired success gaps between policies in an execution run, cell by cell.

    python benchmarks/paired_gaps.py out/humanoid-2/results.json
    python benchmarks/paired_gaps.py out/humanoid/results.json --policy speech2grasp-voices

Every policy of a suite meets the same scenes and clips in a cell, so two policies' success
rates are compared episode by episode: the mean of (policy's success - other's success) over a
cell's episodes, with a 95% interval (normal, over the paired differences), and the episodes
that only one of the two grasped. Multi-object rows are scored by the suite's rule (``success``).
"""

from __future__ import annotations

import argparse
import json
import math
from collections import defaultdict
from pathlib import Path

CASCADES = ("whisper-cascade", "whisper-fast-cascade", "pocketsphinx-cascade")


def paired_gap(mine: dict, other: dict) -> tuple[float, float, int, int]:
    """(mean difference, 95% half-width, only mine, only other's) over the shared episodes."""
    keys = sorted(mine.keys() & other.keys())
    diffs = [float(mine[k]) - float(other[k]) for k in keys]
    n = len(diffs)
    mean = sum(diffs) / n
    var = sum((d - mean) ** 2 for d in diffs) / (n - 1) if n > 1 else 0.0
    return mean, 1.96 * math.sqrt(var / n), diffs.count(1.0), diffs.count(-1.0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, help="an evaluate run's results.json")
    parser.add_argument("--policy", default="speech2grasp")
    parser.add_argument("--against", nargs="+", default=list(CASCADES))
    args = parser.parse_args()
    rows = json.loads(args.results.read_text())["per_episode"]
    success: dict[tuple[str, str], dict] = defaultdict(dict)
    for r in rows:
        if r["metric"] == "execution":
            success[r["condition"], r["policy"]][r["rerun"], r["item"]] = r["success"]
    cells = list(dict.fromkeys(c for c, _ in success))
    named = {p for _, p in success}
    for name in [args.policy, *args.against]:
        if name not in named:
            parser.error(
                f"policy {name!r} has no execution rows in {args.results}; it has {sorted(named)}"
            )
    print(f"| cell | {' | '.join(f'{args.policy} - {o}' for o in args.against)} |")
    print(f"| --- |{' --- |' * len(args.against)}")
    for cell in cells:
        gaps = []
        for other in args.against:
            mean, half, mine, theirs = paired_gap(success[cell, args.policy], success[cell, other])
            gaps.append(f"{mean:+.3f} +- {half:.3f} ({mine} / {theirs})")
        print(f"| {cell} | {' | '.join(gaps)} |")
    print("\n(mean paired difference +- 95% half-width; in parentheses the episodes only the first")
    print(" of the two grasped / only the second)")


if __name__ == "__main__":
    main()
