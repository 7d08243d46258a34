"""From per-episode rows to the aggregated figures: S, U, H over re-runs, latencies.

S, U and H are computed within each re-run (S over items whose category is seen, U over
unseen ones, H their harmonic mean), then averaged over re-runs with their standard deviation
(population, ``ddof=0``, so one re-run gives 0). Latencies pool every episode of every re-run:
median and 95th percentile, in milliseconds.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from s2g_bench.grasp.metrics import success_rates

METRICS = ("detection", "execution")
FIGURES = ("S", "U", "H", "success", "targets_grasped")  # targets_grasped: execution only


def _mean_std(values: Sequence[float]) -> tuple[float, float]:
    v = np.asarray([x for x in values if x is not None and not math.isnan(x)], np.float64)
    if not v.size:
        return float("nan"), float("nan")
    if v.min() == v.max():  # equal re-runs: exactly 0, not the mean's rounding error
        return float(v[0]), 0.0
    return float(v.mean()), float(v.std())


def latency_stats(values: Iterable[float | None], prefix: str) -> dict[str, float | int]:
    """``{prefix}_median``, ``{prefix}_p95`` (ms) of the values that are not None."""
    v = np.asarray([x for x in values if x is not None], np.float64)
    if not v.size:
        return {f"{prefix}_median": float("nan"), f"{prefix}_p95": float("nan")}
    return {
        f"{prefix}_median": round(float(np.median(v)), 3),
        f"{prefix}_p95": round(float(np.percentile(v, 95)), 3),
    }


def rerun_figures(metric: str, runs: Sequence[dict]) -> dict[str, float | int]:
    """S, U, H, success and the counts of one re-run's rows of one (metric, policy, condition),
    and for execution ``targets_grasped``, the mean share of a command's targets held."""
    f = success_rates([r["success"] for r in runs], [r["category_split"] for r in runs])
    if metric == "execution":
        f["targets_grasped"] = float(
            np.mean([r["steps_succeeded"] / len(r["target"].split(",")) for r in runs])
        )
    return f


def over_reruns(per_rerun: Sequence[dict[str, float | int]]) -> dict[str, float]:
    """Each figure of :data:`FIGURES` the re-runs give: its mean and ``<figure>_std``."""
    out: dict[str, float] = {}
    for key in FIGURES:
        if key in per_rerun[0]:
            out[key], out[f"{key}_std"] = _mean_std([f[key] for f in per_rerun])
    return out


def _group(rows: Sequence[dict], keys: tuple[str, ...]) -> dict[tuple, list[dict]]:
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        groups.setdefault(tuple(row[k] for k in keys), []).append(row)
    return groups


def aggregate(rows: Sequence[dict], cards: dict[str, dict] | None = None) -> list[dict[str, Any]]:
    """One row per (metric, policy, condition), in the order the rows first show them.

    Args:
        rows: ``per_episode`` rows (see :mod:`s2g_bench.bench.runners`).
        cards: Policy cards by name, for ``speech_samples``.

    Returns:
        Rows with ``policy``, ``condition``, ``metric``, ``S``/``U``/``H``/``success`` (means
        over re-runs) and their ``_std``, counts, latencies and failure counts.
    """
    cards = cards or {}
    out = []
    for (metric, policy, condition), group in _group(
        rows, ("metric", "policy", "condition")
    ).items():
        per_rerun = [
            rerun_figures(metric, runs) for _, runs in sorted(_group(group, ("rerun",)).items())
        ]
        first = group[0]
        row: dict[str, Any] = {
            "suite": first["suite"],
            "metric": metric,
            "policy": policy,
            "condition": condition,
            "voice": first["voice"],
            "acoustic": first["acoustic"],
            "camera": first["camera"],
            "reruns": len(per_rerun),
            "n_seen": per_rerun[0]["n_seen"],
            "n_unseen": per_rerun[0]["n_unseen"],
        }
        row.update(over_reruns(per_rerun))
        row.update(latency_stats((r["latency_ms"] for r in group), "latency_ms"))
        row.update(latency_stats((r["cls_latency_ms"] for r in group), "cls_latency_ms"))
        row["speech_samples"] = cards.get(policy, {}).get("speech_samples")
        reasons = Counter(r["failure_reason"] for r in group if not r["success"])
        row["failures"] = dict(sorted(reasons.items()))
        out.append(row)
    return out


def throughput_stats(rows: Sequence[dict]) -> dict[str, Any]:
    """Items per second of one policy's detection rows, from their ``amortized_latency_ms``
    (:mod:`~s2g_bench.bench.detection`): over every row (``items_per_s``), over the rows scored
    one at a time (``single_items_per_s``) and over the batched ones (``batched_items_per_s``),
    None where there are none; and ``batched_items``, how many rows were batched."""
    timed = [r for r in rows if r.get("amortized_latency_ms") is not None]

    def rate(group: list[dict]) -> float | None:
        total = sum(r["amortized_latency_ms"] for r in group)
        return round(1e3 * len(group) / total, 2) if group and total > 0 else None

    return {
        "batched_items": sum(bool(r.get("batched")) for r in timed),
        "items_per_s": rate(timed),
        "single_items_per_s": rate([r for r in timed if not r.get("batched")]),
        "batched_items_per_s": rate([r for r in timed if r.get("batched")]),
    }


def latency_table(rows: Sequence[dict]) -> list[dict[str, Any]]:
    """Latency per (policy, metric) over every condition and re-run of the run, and for
    detection the throughput (:func:`throughput_stats`)."""
    out = []
    for (policy, metric), group in _group(rows, ("policy", "metric")).items():
        out.append(
            {
                "policy": policy,
                "metric": metric,
                "n": len(group),
                **latency_stats((r["cls_latency_ms"] for r in group), "cls_latency_ms"),
                **latency_stats((r["latency_ms"] for r in group), "latency_ms"),
                **(throughput_stats(group) if metric == "detection" else {}),
            }
        )
    return out


def json_safe(x: Any) -> Any:
    """NaN and inf become None (JSON has neither); numpy scalars become Python numbers."""
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [json_safe(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x
