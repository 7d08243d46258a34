"""The run's success rates as one Rerun recording, ``out/run.rrd`` (``evaluate --record N``).

Beside the per-episode recordings, it holds each policy's running figures per condition, so
the rates ``report.md`` prints can be watched building up and compared in the viewer:

* ``rates/<metric>/<figure>/<voice>/<acoustic>/<camera>/<policy>``: ``rr.Scalars`` of
  ``<figure>`` (``success``, ``S``, ``U``, ``H``; execution adds ``targets_grasped``, the share
  of a sequence command's targets held) over the first n rows of that (metric, policy,
  condition); a figure that is not yet defined (``U`` before an unseen item) is not logged;
* ``run/suite``: the suite, its policies and conditions (``rr.TextDocument``, static).

Timeline ``trial``: n, the number of detection items or execution episodes scored so far for
that policy and condition (1, 2, ...; re-run 0's first, then re-run 1's...). The figures after
each row are computed as :func:`~s2g_bench.bench.aggregate.aggregate` computes them
(:func:`running_figures`: within each re-run begun so far, then the mean over those re-runs),
so the last point of every series is the ``aggregated`` figure of ``results.json``. The
blueprint, sent once, has a tab per metric with a time-series view per figure.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from s2g_bench.bench.aggregate import FIGURES, over_reruns, rerun_figures

TIMELINE = "trial"


def running_figures(metric: str, rows: Sequence[dict[str, Any]]) -> list[dict[str, float]]:
    """The figures after each row of one (metric, policy, condition), rows in results order.

    Element ``n - 1`` holds each figure of :data:`~s2g_bench.bench.aggregate.FIGURES` over the
    first n rows: per re-run (the current one over its rows so far), then the mean over the
    re-runs begun; NaN where undefined. The last element equals the aggregated row's figures.
    """
    done: list[dict[str, float | int]] = []  # figures of the finished re-runs
    current: list[dict[str, Any]] = []
    out = []
    for row in rows:
        if current and row["rerun"] != current[-1]["rerun"]:
            done.append(rerun_figures(metric, current))
            current = []
        current.append(row)
        means = over_reruns([*done, rerun_figures(metric, current)])
        out.append({k: means[k] for k in FIGURES if k in means})
    return out


def entity_path(metric: str, figure: str, condition: dict[str, str], policy: str) -> str:
    """``rates/<metric>/<figure>/<voice>/<acoustic>/<camera>/<policy>``, parts escaped."""
    import rerun as rr

    parts = (metric, figure, condition["voice"], condition["acoustic"], condition["camera"])
    return "rates/" + "/".join(rr.escape_entity_path_part(p) for p in (*parts, policy))


def _suite_text(results: dict[str, Any]) -> str:
    suite = results["suite"]
    lines = [f"# Suite `{suite['name']}`", "", suite.get("description", ""), "", "Policies:"]
    for name in suite["policies"]:
        info = results["policies"].get(name, {})
        lines.append(f"- `{name}` ({info.get('modality')}): {info.get('description', '')}")
    lines += ["", "Conditions (voice/acoustic/camera noise):"]
    lines += [f"- `{c['name']}`" for c in suite["conditions"]]
    return "\n".join(lines)


def write_run_recording(results: dict[str, Any], path: str | Path) -> Path:
    """Writes the run recording of a ``results.json`` dict to ``path``; returns the path."""
    import rerun as rr
    import rerun.blueprint as rrb

    path = Path(path)
    groups: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for row in results["per_episode"]:
        groups.setdefault((row["metric"], row["policy"], row["condition"]), []).append(row)
    rec = rr.RecordingStream("s2g_bench", recording_id=f"run-{results['suite']['name']}")
    rec.save(path)
    try:
        suite = rr.TextDocument(_suite_text(results), media_type="text/markdown")
        rec.log("run/suite", suite, static=True)
        views: dict[str, dict[str, None]] = {}  # metric -> figures that got a value, in order
        for (metric, policy, condition), rows in groups.items():
            cond = {k: rows[0][k] for k in ("voice", "acoustic", "camera")}
            series: dict[str, tuple[list[int], list[float]]] = {}  # figure -> (n, values)
            for n, figures in enumerate(running_figures(metric, rows), start=1):
                for figure, value in figures.items():
                    if math.isfinite(value):
                        ns, values = series.setdefault(figure, ([], []))
                        ns.append(n)
                        values.append(value)
            for figure, (ns, values) in series.items():
                entity = entity_path(metric, figure, cond, policy)
                rec.log(entity, rr.SeriesLines(names=f"{policy} ({condition})"), static=True)
                rec.send_columns(
                    entity,
                    indexes=[rr.TimeColumn(TIMELINE, sequence=ns)],
                    columns=rr.Scalars.columns(scalars=values),
                )
                views.setdefault(metric, {})[figure] = None
        tabs: list[Any] = [
            rrb.Grid(
                *[
                    rrb.TimeSeriesView(origin=f"rates/{metric}/{f}", name=f"{metric} {f}")
                    for f in figures
                ],
                name=metric,
            )
            for metric, figures in views.items()
        ]
        tabs.append(rrb.TextDocumentView(origin="run/suite", name="suite"))
        rec.send_blueprint(rrb.Blueprint(rrb.Tabs(*tabs), rrb.TimePanel(timeline=TIMELINE)))
    finally:
        rec.flush()
        rec.disconnect()
    return path
