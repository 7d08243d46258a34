"""``s2g-bench evaluate``: a suite's policies x conditions x re-runs, in worker processes.

The work is cut into :class:`~s2g_bench.bench.runners.Unit` slices (a few detection items or
execution episodes of one re-run, every condition and policy inside; see
:mod:`~s2g_bench.bench.detection` and :mod:`~s2g_bench.bench.execution`) and run in
``workers`` spawned processes, one thread each, or in this process for ``workers=1``
(:mod:`~s2g_bench.bench.pool`), or on Ray actors (:mod:`~s2g_bench.bench.ray_backend`).
Each finished unit is written to ``out/units/`` as it comes, so a killed run, started again,
runs only what is missing (:mod:`~s2g_bench.bench.resume`). Every item's randomness is a
function of (suite seed, re-run, item), and the rows are sorted by (metric, policy,
condition, re-run, item), so the same suite gives the same ``results.json`` with any number
of workers, on either backend, resumed or not, latencies aside.

Output, in ``out/``:

* ``results.json``: ``suite`` (resolved), ``dataset`` (its folder name), ``policies``
  (kind, modality, speech samples, card description, and ``source``: ``shipped``, ``entry
  point MODULE:ATTR`` or ``folder PATH`` for one from ``--policy-dir``), ``per_episode``
  (suite, metric, policy, condition, voice, acoustic, camera, rerun, item, seed,
  category_split, instruction, transcript, rect, success, failure_reason, cls_latency_ms,
  latency_ms; detection adds scene_seed, target, target_part, n_objects (rows of
  :func:`~s2g_bench.data.scoring.score_detections` plus the run's fields); execution adds
  object_split, speech_seed, steps, steps_succeeded, step_transcripts), ``aggregated`` (see
  :func:`~s2g_bench.bench.aggregate.aggregate`) and ``latency`` per policy;
* ``report.md`` with ``detection.png``, ``execution.png``, ``latency.png``;
* with ``record > 0``, ``recordings/<policy>/<condition>/episode_XXXX.rrd`` and ``run.rrd``,
  the running success rates of every policy and condition
  (:mod:`~s2g_bench.bench.run_recording`).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from s2g_bench.bench.aggregate import aggregate, json_safe, latency_table
from s2g_bench.bench.pool import run_pool, run_serial, user_voice_specs
from s2g_bench.bench.resume import RunFolder, fingerprint, unit_key
from s2g_bench.bench.runners import Unit
from s2g_bench.bench.suites import Suite
from s2g_bench.errors import ConfigError
from s2g_bench.progress import Counts

SCHEMA_VERSION = 1
BACKENDS = ("local", "ray")


def resolve_dataset(suite: Suite, progress: bool = True) -> str | None:
    """The test-split folder for detection: the suite's, the full dataset's when it holds
    enough test samples, else a test-only one generated under ``.cache/datasets/`` (its
    scenes are the first of the full dataset's test split, see ``data/generate.py``)."""
    from s2g_bench.data.dataset import load_data_config
    from s2g_bench.data.generate import DataConfig, generate
    from s2g_bench.paths import cache_dir, default_dataset_dir

    n = suite.detection.items
    if n == 0:
        return None
    if suite.detection.dataset:
        root = Path(suite.detection.dataset)
        have = load_data_config(root).samples["test"]
        if have < n:
            raise ConfigError(f"{root} holds {have} test samples; the suite asks for {n}")
        return str(root)
    ref = DataConfig()
    full = default_dataset_dir()
    if (full / "manifest.json").exists():
        cfg = load_data_config(full)
        if replace(cfg, samples=ref.samples) == ref and cfg.samples["test"] >= n:
            return str(full)
    root = cache_dir() / "datasets" / f"s2g-test-{n}"
    if not (root / "manifest.json").exists():
        generate(root, replace(ref, samples={"train": 0, "val": 0, "test": n}), progress)
    return str(root)


def plan_units(
    suite: Suite, workers: int, record: int = 0, done: frozenset[tuple[str, int, int]] = frozenset()
) -> list[Unit]:
    """The suite's work in slices of about a quarter of a worker's share, execution first,
    leaving out the ``(kind, rerun, item)`` in ``done`` (finished by an earlier run)."""
    units: list[Unit] = []
    ex, det = suite.execution, suite.detection
    episodes = ex.episodes * len(ex.object_splits)
    for kind, n in (("execution", episodes), ("detection", det.items)):
        size = max(1, min(25, math.ceil(n * suite.reruns / (4 * workers))))
        for r in range(suite.reruns):
            todo = [i for i in range(n) if (kind, r, i) not in done]
            for start in range(0, len(todo), size):
                items = tuple(todo[start : start + size])
                rec = (
                    tuple(e for e in items if e < record) if kind == "execution" and r == 0 else ()
                )
                units.append(Unit(kind, r, items, rec))
    return units


def _sort_key(suite: Suite):
    pol = {p: i for i, p in enumerate(suite.policies)}
    cond = {c.name: i for i, c in enumerate(suite.conditions)}
    metric = {"detection": 0, "execution": 1}
    return lambda r: (
        metric[r["metric"]],
        pol[r["policy"]],
        cond[r["condition"]],
        r["rerun"],
        r["item"],
    )


def _run_units(
    backend: str, ray_address: str | None, workers: int, specs: list, work: tuple
) -> None:
    """``work``: suite, dataset, out, units by key, ``done`` and ``tick`` (see ``pool``)."""
    suite, dataset, out, units, done, tick = work
    if backend == "ray":
        from s2g_bench.bench.ray_backend import run_ray

        run_ray(suite, dataset, out, units, done, tick, workers, specs, ray_address)
    elif workers == 1:
        run_serial(suite, dataset, out, units, done, tick)
    else:
        run_pool(suite, dataset, out, units, done, tick, workers, specs)


def evaluate_suite(
    suite: Suite,
    out: str | Path,
    workers: int = 2,
    record: int = 0,
    progress: bool = True,
    backend: str = "local",
    ray_address: str | None = None,
) -> dict[str, Any]:
    """Runs ``suite`` and writes ``results.json`` and ``report.md`` under ``out``.

    The units an earlier, killed run of the same suite, policies and code finished in ``out``
    are read back instead of run again (:mod:`~s2g_bench.bench.resume`).

    Args:
        suite: The suite, overrides applied.
        out: Output folder (created).
        workers: Processes (``local``; 1 runs in this process) or Ray actors (``ray``).
        record: Record the first ``record`` execution episodes of re-run 0, for every policy
            and condition, to Rerun files, and the run's running success rates to
            ``out/run.rrd``.
        progress: Show tqdm bars.
        backend: ``"local"`` (processes of this machine) or ``"ray"`` (Ray actors).
        ray_address: The Ray cluster to run on; None starts a local Ray (``backend="ray"``).

    Returns:
        The ``results.json`` content.

    Raises:
        UnknownObjectError, PolicyUnavailableError, ConfigError: before any work starts.
        RunMismatchError: ``out`` holds an unfinished run of another suite, policy or code.
        MissingExtraError: ``backend="ray"`` without Ray installed.
    """
    from tqdm import tqdm

    from s2g_bench.bench.report import write_report
    from s2g_bench.policies.registry import check_available, policy_origin

    if workers < 1:
        raise ConfigError(f"workers must be >= 1, got {workers}")
    if record < 0:
        raise ConfigError(f"record must be >= 0, got {record}")
    if backend not in BACKENDS:
        raise ConfigError(f"unknown backend {backend!r}; known: {', '.join(BACKENDS)}")
    if ray_address is not None and backend != "ray":
        raise ConfigError(f"a Ray address ({ray_address}) needs backend 'ray', not {backend!r}")
    if backend == "ray":
        from s2g_bench.ray_runtime import require_ray

        require_ray()  # the missing extra is named before any work
    if suite.detection.items == 0 and suite.execution.episodes == 0:
        raise ConfigError(f"suite {suite.name!r} has no detection items and no episodes to run")
    start = time.perf_counter()
    cards = {name: check_available(name) for name in suite.policies}  # fail before forking
    specs = user_voice_specs(list(dict.fromkeys(c.voice for c in suite.conditions)))
    out = Path(out).resolve()  # workers may run elsewhere (Ray)
    out.mkdir(parents=True, exist_ok=True)
    dataset = resolve_dataset(suite, progress)
    dataset = None if dataset is None else str(Path(dataset).resolve())
    folder = RunFolder(out, fingerprint(suite, dataset))
    finished = folder.open()
    done_items = frozenset((u.kind, u.rerun, i) for u, _ in finished.values() for i in u.items)
    units = {unit_key(u): u for u in plan_units(suite, workers, record, done_items)}
    rows = [row for _, unit_rows in finished.values() for row in unit_rows]
    per_item = len(suite.conditions) * len(suite.policies)
    total = (sum(len(u.items) for u in units.values()) + len(done_items)) * per_item
    with tqdm(
        total=total,
        initial=len(rows),
        desc=f"evaluate {suite.name}",
        unit="grasp",
        disable=not progress,
    ) as bar:
        counts = Counts(bar.update)

        def done(key: str, unit_rows: list[dict[str, Any]]) -> None:
            rows.extend(folder.save(key, units[key], unit_rows))
            counts.finish(key, len(unit_rows))

        work = (suite, dataset, str(out), list(units.items()), done, counts.report)
        if units:  # none when a killed run had finished them all
            _run_units(backend, ray_address, workers, specs, work)
    rows.sort(key=_sort_key(suite))
    results = json_safe(
        {
            "schema_version": SCHEMA_VERSION,
            "suite": suite.to_json(),
            "dataset": None if dataset is None else Path(dataset).name,
            "policies": {
                n: {
                    "kind": c.get("kind"),
                    "modality": c.get("modality"),  # as the card says; None if it does not
                    "speech_samples": c.get("speech_samples"),
                    "description": c.get("description", ""),
                    "source": policy_origin(n),
                }
                for n, c in cards.items()
            },
            "per_episode": rows,
            "aggregated": aggregate(rows, cards),
            "latency": latency_table(rows),
        }
    )
    (out / "results.json").write_text(json.dumps(results, indent=1, allow_nan=False) + "\n")
    if record > 0:
        from s2g_bench.bench.run_recording import write_run_recording

        write_run_recording(results, out / "run.rrd")
    run: dict[str, Any] = {"workers": workers}
    if backend != "local":
        run["backend"] = backend
    if finished:
        run["resumed"] = f"{len(finished)} units read back"
    run["wall time"] = f"{time.perf_counter() - start:.0f} s"
    write_report(results, out, run)
    folder.close()
    return results
