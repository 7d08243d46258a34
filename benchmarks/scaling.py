"""How a suite scales with workers: 1 and 2 local worker processes, and Ray on 1 and 2 nodes.

    python benchmarks/scaling.py                        # quick, 32 items, 2 episodes a split
    python benchmarks/scaling.py --items 8 --episodes 1 --policies gt-oracle text-oracle
    python benchmarks/scaling.py --suite humanoid --items 0 --episodes 25 --reruns 1 --no-ray \
        --policies gt-oracle text-oracle whisper-cascade whisper-fast-cascade \
        pocketsphinx-cascade speech2grasp speech2grasp-nodwt speech2grasp-voices

Every configuration runs the same suite, one after the other in one run, after an untimed run
that fills the speech cache (so that none of them pays for synthesis the others get free).
Each runs in a fresh process that has imported the package but loaded no policy, so each pays
its own workers' start-up (policies loaded and warmed up: in that process for 1 local
worker, in spawned processes or Ray actors otherwise); the figure is ``evaluate_suite``'s wall
time, split at the first row a worker reports (``evaluate``'s progress counts, recorded by
wrapping :class:`~s2g_bench.progress.Counts`). The Ray nodes are simulated on this machine
(``ray.cluster_utils.Cluster``, one CPU a node, started before the clock), so they share its
cores as the local workers do. Every configuration must give the 1-worker run's results
(latencies aside); the script says whether they did. Issue 52 asks that 2 workers run a suite
at least 1.7x as fast as 1.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path
from typing import Any

from timed_run import timed_evaluate

from s2g_bench.bench.suites import load_suite


def _strip_latency(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _strip_latency(v) for k, v in x.items() if "latency" not in k}
    if isinstance(x, list):
        return [_strip_latency(v) for v in x]
    return x


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="quick")
    parser.add_argument("--items", type=int, default=32, help="detection items")
    parser.add_argument("--episodes", type=int, default=2, help="execution episodes a split")
    parser.add_argument(
        "--policies", nargs="+", default=["gt-oracle", "text-oracle", "whisper-cascade"]
    )
    parser.add_argument("--reruns", type=int, help="re-runs (default: the suite's)")
    parser.add_argument("--no-ray", action="store_true", help="local workers only")
    args = parser.parse_args()
    suite = load_suite(args.suite).override(
        items=args.items, episodes=args.episodes, policies=args.policies, reruns=args.reruns
    )
    rows = len(suite.conditions) * len(suite.policies) * suite.reruns
    rows *= args.items + args.episodes * len(suite.execution.object_splits)
    print(
        f"suite {suite.name}: {', '.join(suite.policies)} x {len(suite.conditions)} conditions, "
        f"{args.items} items + {args.episodes} episodes a split: {rows} rows; "
        f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}"
    )
    configs: list[tuple[str, int]] = [("local", 1), ("local", 2)]
    if not args.no_ray:
        configs += [("ray", 1), ("ray", 2)]
    with tempfile.TemporaryDirectory(prefix="s2g-scaling-") as tmp:
        root = Path(tmp)
        warm, _, _ = timed_evaluate("local", 1, suite, root / "warm-up")  # fills the speech cache
        print(f"warm-up (1 local worker, cold speech cache): {warm:.1f} s")
        times, first = {}, None
        for backend, n in configs:
            wall, start, results = timed_evaluate(backend, n, suite, root / f"{backend}-{n}")
            times[backend, n] = (wall, start)
            first = first or _strip_latency(results)
            same = "same results" if _strip_latency(results) == first else "RESULTS DIFFER"
            print(f"{backend} x{n}: {wall:.1f} s, first row at {start:.1f} s ({same})", flush=True)
    print(f"load average at the end {os.getloadavg()[0]:.1f}")
    base, base_start = times["local", 1]
    print(
        "\n| backend | workers (Ray: nodes of 1 CPU) | wall s | speed-up | first row s "
        "| rows/s after it | its speed-up |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for (backend, n), (wall, start) in times.items():
        rate, base_rate = rows / (wall - start), rows / (base - base_start)
        print(
            f"| {backend} | {n} | {wall:.1f} | {base / wall:.2f}x | {start:.1f} | {rate:.2f} "
            f"| {rate / base_rate:.2f}x |"
        )


if __name__ == "__main__":
    main()
