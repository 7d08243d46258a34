"""The results and report of an unfinished run's complete re-runs.

    python benchmarks/interim_report.py out/humanoid --to out/humanoid-interim
    python benchmarks/paired_gaps.py out/humanoid-interim/results.json

A long run (``humanoid`` takes hours here) keeps each finished unit in ``OUT/units/`` until it
ends. This reads the units of its first complete re-runs (all of them, or the first
``--reruns K``), checked against the run's fingerprint and this checkout's source, and writes
the ``results.json`` and ``report.md`` that the same ``s2g-bench evaluate`` with ``--reruns
K`` would write: every episode's and item's seed is a function of (suite seed, re-run, item),
not of the number of re-runs. Latencies are the run's own (timed beside its other work); the
report's "Run" line names the folder the units came from. The run itself is left as it is,
to be finished with ``s2g-bench evaluate --resume OUT``.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from dataclasses import replace
from pathlib import Path

from s2g_bench.bench.aggregate import aggregate, json_safe, latency_table
from s2g_bench.bench.evaluate import SCHEMA_VERSION, _sort_key, resolve_dataset
from s2g_bench.bench.report import write_report
from s2g_bench.bench.resume import RunFolder, fingerprint, resumed_suite
from s2g_bench.errors import S2GError
from s2g_bench.policies.registry import check_available, policy_origin


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="the unfinished run's --out folder")
    parser.add_argument("--to", type=Path, required=True, help="where to write the report")
    parser.add_argument(
        "--reruns", type=int, default=None, help="first K re-runs (default all complete)"
    )
    args = parser.parse_args()
    try:
        suite = resumed_suite(args.run)
        dataset = resolve_dataset(suite, progress=False)
        finished = RunFolder(args.run, fingerprint(suite, dataset)).open()
    except S2GError as exc:
        parser.error(str(exc))
    wanted = {
        "execution": suite.execution.episodes * len(suite.execution.object_splits),
        "detection": suite.detection.items,
    }
    done = Counter((u.kind, u.rerun) for u, _ in finished.values() for _ in u.items)
    complete = 0
    while complete < suite.reruns and all(done[k, complete] == n for k, n in wanted.items()):
        complete += 1
    k = complete if args.reruns is None else args.reruns
    if not 1 <= k <= complete:
        parser.error(
            f"--reruns {k}: {args.run} has {complete} complete re-run(s) of {suite.reruns} "
            f"({sum(done.values())} of {sum(wanted.values()) * suite.reruns} items and episodes)"
        )
    part = replace(suite, reruns=k)
    units = [(u, rows) for u, rows in finished.values() if u.rerun < k]
    rows = sorted((r for _, unit_rows in units for r in unit_rows), key=_sort_key(part))
    cards = {name: check_available(name) for name in part.policies}
    results = json_safe(
        {
            "schema_version": SCHEMA_VERSION,
            "suite": part.to_json(),
            "dataset": None if dataset is None else Path(dataset).name,
            "policies": {
                n: {
                    "kind": c.get("kind"),
                    "modality": c.get("modality"),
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
    args.to.mkdir(parents=True, exist_ok=True)
    (args.to / "results.json").write_text(json.dumps(results, indent=1, allow_nan=False) + "\n")
    run = {"interim": f"re-runs 1-{k} of {suite.reruns}, {len(units)} units of {args.run}"}
    print(write_report(results, args.to, run))


if __name__ == "__main__":
    main()
