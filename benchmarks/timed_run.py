"""One timed ``evaluate_suite`` run in a fresh process, for the benchmark scripts.

The figure is ``evaluate_suite``'s wall time, split at the first row a worker reports
(``evaluate``'s progress counts, recorded by wrapping :class:`~s2g_bench.progress.Counts`): the
time before it is start-up (policies loaded and warmed up, workers spawned), the time after it
the rows' own.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import time
from pathlib import Path
from typing import Any

from s2g_bench.bench.suites import Suite


def _child(backend: str, n: int, suite: Suite, out: str, cache: str | None, answer: Any) -> None:
    """One configuration, in a fresh process: (wall s, first row s) to ``answer``."""
    if cache is not None:
        os.environ["S2G_CACHE"] = cache  # read at call time, inherited by the spawned workers
    from s2g_bench.bench import evaluate
    from s2g_bench.progress import Counts

    first: list[float] = []

    class TimedCounts(Counts):
        def __init__(self, update: Any) -> None:
            def timed(k: int) -> None:
                if not first and k > 0:
                    first.append(time.perf_counter())
                update(k)

            super().__init__(timed)

    evaluate.Counts = TimedCounts  # type: ignore[misc]
    cluster = None
    if backend == "ray":
        import ray
        from ray.cluster_utils import Cluster

        cluster = Cluster(
            initialize_head=True, head_node_args={"num_cpus": 1, "include_dashboard": False}
        )
        for _ in range(n - 1):
            cluster.add_node(num_cpus=1)
        ray.init(address=cluster.address, logging_level="WARNING")
    try:
        t0 = time.perf_counter()
        evaluate.evaluate_suite(suite, out, workers=n, progress=False, backend=backend)
        answer.put((time.perf_counter() - t0, first[0] - t0))
    finally:
        if cluster is not None:
            ray.shutdown()
            cluster.shutdown()


def timed_evaluate(
    backend: str, workers: int, suite: Suite, out: Path, cache: Path | None = None
) -> tuple[float, float, dict[str, Any]]:
    """Runs ``suite`` into ``out`` in a fresh spawned process.

    Args:
        backend: ``"local"`` or ``"ray"`` (Ray nodes of one CPU each, simulated here).
        workers: worker processes, or Ray nodes.
        suite: the suite, already overridden to the size to time.
        out: the run's folder.
        cache: ``S2G_CACHE`` for the run (None: the caller's).

    Returns:
        (wall s, first row s, the run's ``results.json``).
    """
    ctx = multiprocessing.get_context("spawn")
    answer = ctx.Queue()
    args = (backend, workers, suite, str(out), None if cache is None else str(cache), answer)
    child = ctx.Process(target=_child, args=args)
    child.start()
    wall, start = answer.get()
    child.join()
    return wall, start, json.loads((out / "results.json").read_text())
