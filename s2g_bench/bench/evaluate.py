"""``s2g-bench evaluate``: a suite's policies x conditions x re-runs, in worker processes.

The work is cut into :class:`~s2g_bench.bench.runners.Unit` slices (a few detection items or
execution episodes of one re-run, every condition and policy inside; see
:mod:`~s2g_bench.bench.detection` and :mod:`~s2g_bench.bench.execution`) and run in
``workers`` spawned processes, one thread each, or in this process for ``workers=1``
(:mod:`~s2g_bench.bench.pool`). Every item's
randomness is a function of (suite seed, re-run, item), and the rows are sorted by (metric,
policy, condition, re-run, item), so the same suite gives the same ``results.json`` with any
number of workers, latencies aside.

Output, in ``out/``:

* ``results.json``: ``suite`` (resolved), ``dataset`` (its folder name), ``policies``
  (kind, modality, speech samples, card description, and ``source``: ``shipped``, ``entry
  point MODULE:ATTR`` or ``folder PATH`` for one from ``--policy-dir``), ``per_episode`` (suite, metric, policy, condition, voice, acoustic, camera,
  rerun, item, seed, category_split, instruction, transcript, rect, success,
  failure_reason, cls_latency_ms, latency_ms; detection adds scene_seed, target, target_part,
  n_objects (rows of :func:`~s2g_bench.data.scoring.score_detections` plus the run's fields);
  execution adds object_split, speech_seed, steps, steps_succeeded, step_transcripts),
  ``aggregated`` (see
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
from s2g_bench.bench.runners import Unit
from s2g_bench.bench.suites import Suite
from s2g_bench.errors import ConfigError

SCHEMA_VERSION = 1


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


def plan_units(suite: Suite, workers: int, record: int = 0) -> list[Unit]:
    """The suite's work in slices of about a quarter of a worker's share, execution first."""
    units: list[Unit] = []
    ex, det = suite.execution, suite.detection
    episodes = ex.episodes * len(ex.object_splits)
    for kind, n in (("execution", episodes), ("detection", det.items)):
        size = max(1, min(25, math.ceil(n * suite.reruns / (4 * workers))))
        for r in range(suite.reruns):
            for start in range(0, n, size):
                items = tuple(range(start, min(n, start + size)))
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


def evaluate_suite(
    suite: Suite,
    out: str | Path,
    workers: int = 2,
    record: int = 0,
    progress: bool = True,
) -> dict[str, Any]:
    """Runs ``suite`` and writes ``results.json`` and ``report.md`` under ``out``.

    Args:
        suite: The suite, overrides applied.
        out: Output folder (created).
        workers: Processes; 1 runs in this process.
        record: Record the first ``record`` execution episodes of re-run 0, for every policy
            and condition, to Rerun files, and the run's running success rates to
            ``out/run.rrd``.
        progress: Show tqdm bars.

    Returns:
        The ``results.json`` content.

    Raises:
        UnknownObjectError, PolicyUnavailableError, ConfigError: before any work starts.
    """
    from tqdm import tqdm

    from s2g_bench.bench.report import write_report
    from s2g_bench.policies.registry import check_available, policy_origin

    if workers < 1:
        raise ConfigError(f"workers must be >= 1, got {workers}")
    if record < 0:
        raise ConfigError(f"record must be >= 0, got {record}")
    if suite.detection.items == 0 and suite.execution.episodes == 0:
        raise ConfigError(f"suite {suite.name!r} has no detection items and no episodes to run")
    start = time.perf_counter()
    cards = {name: check_available(name) for name in suite.policies}  # fail before forking
    specs = user_voice_specs(list(dict.fromkeys(c.voice for c in suite.conditions)))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    dataset = resolve_dataset(suite, progress)
    units = plan_units(suite, workers, record)
    per_item = len(suite.conditions) * len(suite.policies)
    total = sum(len(u.items) for u in units) * per_item
    with tqdm(
        total=total, desc=f"evaluate {suite.name}", unit="grasp", disable=not progress
    ) as bar:
        if workers == 1:
            rows = run_serial(suite, dataset, str(out), units, bar.update)
        else:
            rows = run_pool(suite, dataset, str(out), units, bar.update, workers, specs)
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
    run = {"workers": workers, "wall time": f"{time.perf_counter() - start:.0f} s"}
    write_report(results, out, run)
    return results
