"""The Ray backend: a tiny suite and a tiny dataset on a local two-node cluster (one CPU each).

Ray is an optional extra, so the tests that run it skip without it (CI installs it); the
missing-extra error and the local pool's per-row progress are checked either way. The suite
is ``tests/fragile_policy.py``'s (gt-oracle and ``fragile``, 2 re-runs x 2 conditions x
(4 items + 2 episodes) at 96x96). ``fragile`` kills the first actor process that makes its
3rd call (the warm-up is the 1st), in the middle of that actor's first unit, so the unit must
be retried on a new actor and the results must still be the serial run's.
"""

import importlib.util
import json
import os
import sys

import pytest

from s2g_bench.bench.evaluate import evaluate_suite, plan_units
from s2g_bench.bench.pool import run_pool
from s2g_bench.bench.resume import unit_key
from s2g_bench.bench.suites import load_suite
from s2g_bench.data.generate import DataConfig, generate
from s2g_bench.policies import registry
from s2g_bench.progress import Counts
from s2g_bench.ray_runtime import MissingExtraError
from tests.fragile_policy import write_fragile
from tests.results_compare import without_latencies

needs_ray = pytest.mark.skipif(
    importlib.util.find_spec("ray") is None,
    reason="Ray is not installed (the optional extra: pip install -e '.[ray]')",
)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("ray")
    folder, suite_path = write_fragile(root, "s2g_test_fragile_ray")
    name = registry.add_policy_dir(folder)
    suite = load_suite(suite_path)
    suite = suite.override(policies=[*suite.policies, name])
    yield root, suite
    registry.remove_policy_dir(name)


@pytest.fixture(scope="module")
def serial(tiny):
    root, suite = tiny
    return evaluate_suite(suite, root / "serial", workers=1, progress=False)


@pytest.fixture(scope="module")
def cluster():
    """A head and a second node of one CPU each; this process is connected to it."""
    import ray
    from ray.cluster_utils import Cluster

    c = Cluster(initialize_head=True, head_node_args={"num_cpus": 1, "include_dashboard": False})
    c.add_node(num_cpus=1)
    ray.init(address=c.address, logging_level="WARNING")
    yield c
    ray.shutdown()
    c.shutdown()


@needs_ray
def test_two_nodes_equal_serial_with_an_actor_killed_mid_unit(
    tiny, serial, cluster, tmp_path, monkeypatch
):
    root, suite = tiny
    marker = tmp_path / "killed"
    monkeypatch.setenv("S2G_TEST_KILL_AT", "3")
    monkeypatch.setenv("S2G_TEST_KILL_MARKER", str(marker))
    out = tmp_path / "ray"
    results = evaluate_suite(
        suite, out, workers=2, progress=False, backend="ray", ray_address=cluster.address
    )
    assert marker.exists()  # an actor's process was killed in its first unit
    assert without_latencies(results) == without_latencies(serial)
    assert json.loads((out / "results.json").read_text()) == results
    assert "backend ray" in (out / "report.md").read_text()


def _progress(backend, suite, out, monkeypatch, address=None):
    """(key, running count) reports and (key, rows) results of a run of every unit."""
    monkeypatch.setenv("S2G_TEST_SLOW_S", "0.3")  # a unit's 4 rows take >= 0.6 s
    units = [(unit_key(u), u) for u in plan_units(suite, 2)]
    events: list[tuple[str, str, int]] = []

    def tick(key, count):
        events.append(("tick", key, count))

    def done(key, rows):
        events.append(("done", key, len(rows)))

    if backend == "ray":
        from s2g_bench.bench.ray_backend import run_ray

        run_ray(suite, None, str(out), units, done, tick, 2, (), address)
    else:
        run_pool(suite, None, str(out), units, done, tick, 2)
    return units, events


@pytest.mark.parametrize("backend", ["local", pytest.param("ray", marks=needs_ray)])
def test_progress_is_counted_per_row_not_per_unit(backend, tiny, tmp_path, monkeypatch, request):
    suite = tiny[1].override(items=0)  # 4 execution units of 1 episode, no dataset needed
    address = request.getfixturevalue("cluster").address if backend == "ray" else None
    units, events = _progress(backend, suite, tmp_path, monkeypatch, address)
    totals = {key: n for kind, key, n in events if kind == "done"}
    assert set(totals) == {key for key, _ in units}
    partial = [(key, n) for kind, key, n in events if kind == "tick" and 0 < n < totals[key]]
    assert partial, events  # some unit was seen part-way through
    shown: list[int] = []
    counts = Counts(shown.append)
    for kind, key, n in events:
        if kind == "tick":
            counts.report(key, n)
        else:
            counts.finish(key, n)
    assert sum(shown) == sum(totals.values())  # each row counted once


def test_counts_count_a_retried_task_once():
    shown: list[int] = []
    counts = Counts(shown.append)
    counts.report("a", 3)
    counts.report("a", 1)  # the retry, from 0 again
    counts.report("a", 4)
    counts.finish("a", 6)
    counts.report("a", 5)  # late, after the result
    counts.report("b", 2)
    assert sum(shown) == 8 and shown == [3, 1, 2, 2]


@needs_ray
def test_generate_shards_on_ray_equal_local(cluster, tmp_path):
    cfg = DataConfig(samples={"train": 4, "val": 2, "test": 3}, samples_per_shard=2, resolution=64)
    local = generate(tmp_path / "local", cfg, progress=False)
    ray_made = generate(tmp_path / "ray", cfg, progress=False, backend="ray")
    assert ray_made == local  # every shard's sha256


def test_missing_ray_names_the_extra(tiny, tmp_path, monkeypatch):
    _, suite = tiny
    monkeypatch.setitem(sys.modules, "ray", None)  # as if not installed
    with pytest.raises(
        MissingExtraError, match=r"optional extra 'ray'.*pip install -e '\.\[ray\]'"
    ):
        evaluate_suite(suite, tmp_path / "out", backend="ray", progress=False)
    assert not (tmp_path / "out").exists()  # before any work
    with pytest.raises(MissingExtraError, match="optional extra 'ray'"):
        generate(tmp_path / "data", DataConfig(samples={"train": 0, "val": 0, "test": 1}),
                 progress=False, backend="ray")  # fmt: skip


@needs_ray
def test_a_node_removed_mid_run_costs_only_its_unit(tiny, serial, cluster, tmp_path, monkeypatch):
    """The second node goes once the first unit is on disk; its actor's unit is run again on
    the head, whose actor then runs the rest (the replacement finds no free CPU)."""
    import threading
    import time

    _, suite = tiny
    monkeypatch.setenv("S2G_TEST_SLOW_S", "0.1")
    out = tmp_path / "ray"
    node = cluster.list_all_nodes()[1]
    removed = threading.Event()

    def remove_when_started():
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if len(list((out / "units").glob("*-*.json"))) >= 1:
                cluster.remove_node(node, allow_graceful=False)
                removed.set()
                return
            time.sleep(0.05)

    thread = threading.Thread(target=remove_when_started)
    thread.start()
    try:
        results = evaluate_suite(suite, out, workers=2, progress=False, backend="ray")
    finally:
        thread.join()
        cluster.add_node(num_cpus=1)
    assert removed.is_set()
    assert without_latencies(results) == without_latencies(serial)


@needs_ray
def test_workers_get_the_drivers_openmp_threads(cluster, monkeypatch):
    """Ray starts workers with OMP_NUM_THREADS=1; Whisper's decoding depends on it, so the
    actors get the driver's count (here: unset, OpenMP's default of this process's CPUs)."""
    import ray

    from s2g_bench.ray_runtime import omp_threads, runtime_env

    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    monkeypatch.setenv("S2G_TEST_PASSED_ON", "yes")

    def seen():
        import os

        return os.environ.get("OMP_NUM_THREADS"), os.environ.get("S2G_TEST_PASSED_ON")

    got = ray.get(ray.remote(seen).options(runtime_env=runtime_env()).remote())
    assert got == (omp_threads(), "yes") and omp_threads() == str(len(os.sched_getaffinity(0)))
