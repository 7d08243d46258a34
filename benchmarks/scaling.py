"""How a suite scales with workers: 1 and 2 local worker processes, and Ray on 1 and 2 nodes.

    python benchmarks/scaling.py                        # quick, 16 items, 2 episodes a split
    python benchmarks/scaling.py --items 8 --episodes 1 --policies gt-oracle text-oracle

Every configuration runs the same suite, side by side in one run, after an untimed run that
fills the speech cache (so that none of them pays for synthesis the others get free); the
figure is ``evaluate_suite``'s wall time, workers' start-up (policies loaded and warmed up)
included. The Ray nodes are simulated on this machine (``ray.cluster_utils.Cluster``, one CPU
a node), so they share its cores as the local workers do. Every configuration must give the
1-worker run's results (latencies aside); the script says whether they did. Issue 52 asks
that 2 workers run a suite at least 1.7x as fast as 1.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

from s2g_bench.bench.evaluate import evaluate_suite
from s2g_bench.bench.suites import Suite, load_suite


def _strip_latency(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _strip_latency(v) for k, v in x.items() if "latency" not in k}
    if isinstance(x, list):
        return [_strip_latency(v) for v in x]
    return x


def _local(suite: Suite, out: Path, workers: int) -> tuple[float, dict]:
    t0 = time.perf_counter()
    results = evaluate_suite(suite, out, workers=workers, progress=False)
    return time.perf_counter() - t0, results


def _ray(suite: Suite, out: Path, nodes: int) -> tuple[float, dict]:
    """On a simulated cluster of ``nodes`` nodes of one CPU (its start-up not timed)."""
    import ray
    from ray.cluster_utils import Cluster

    cluster = Cluster(
        initialize_head=True, head_node_args={"num_cpus": 1, "include_dashboard": False}
    )
    for _ in range(nodes - 1):
        cluster.add_node(num_cpus=1)
    ray.init(address=cluster.address, logging_level="WARNING")
    try:
        t0 = time.perf_counter()
        results = evaluate_suite(suite, out, workers=nodes, progress=False, backend="ray")
        return time.perf_counter() - t0, results
    finally:
        ray.shutdown()
        cluster.shutdown()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="quick")
    parser.add_argument("--items", type=int, default=16, help="detection items")
    parser.add_argument("--episodes", type=int, default=2, help="execution episodes a split")
    parser.add_argument(
        "--policies", nargs="+", default=["gt-oracle", "text-oracle", "whisper-cascade"]
    )
    parser.add_argument("--no-ray", action="store_true", help="local workers only")
    args = parser.parse_args()
    suite = load_suite(args.suite).override(
        items=args.items, episodes=args.episodes, policies=args.policies
    )
    rows_per_run = len(suite.conditions) * len(suite.policies) * suite.reruns
    rows_per_run *= args.items + args.episodes * len(suite.execution.object_splits)
    print(
        f"suite {suite.name}: {', '.join(suite.policies)} x {len(suite.conditions)} conditions, "
        f"{args.items} items + {args.episodes} episodes a split: {rows_per_run} rows"
    )
    configs: list[tuple[str, int]] = [("local", 1), ("local", 2)]
    if not args.no_ray:
        configs += [("ray", 1), ("ray", 2)]
    with tempfile.TemporaryDirectory(prefix="s2g-scaling-") as tmp:
        root = Path(tmp)
        warm, _ = _local(suite, root / "warm-up", 1)  # fills the speech cache
        print(f"warm-up (1 local worker, cold speech cache): {warm:.1f} s")
        times, first = {}, None
        for backend, n in configs:
            out = root / f"{backend}-{n}"
            run = _local if backend == "local" else _ray
            times[backend, n], results = run(suite, out, n)
            first = first or _strip_latency(results)
            same = "same results" if _strip_latency(results) == first else "RESULTS DIFFER"
            print(f"{backend} x{n}: {times[backend, n]:.1f} s ({same})", flush=True)
    base = times["local", 1]
    print("\n| backend | workers (Ray: nodes of 1 CPU) | wall s | rows/s | speed-up vs 1 local |")
    print("| --- | --- | --- | --- | --- |")
    for (backend, n), t in times.items():
        print(f"| {backend} | {n} | {t:.1f} | {rows_per_run / t:.2f} | {base / t:.2f}x |")


if __name__ == "__main__":
    main()
