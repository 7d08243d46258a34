"""Report tables computed from the per-episode rows: the two multi-object rules and Table V.

``aggregated`` (:mod:`~s2g_bench.bench.aggregate`) scores a multi-object episode by its
``success``, under the suite's ``order``. :func:`order_figures` scores the same rows under both
rules (``"any"``: ``success``; ``"strict"``: ``success_strict``), within each re-run and then
over re-runs as ``aggregated`` does; :func:`order_lines` prints them. :func:`table_v_lines`
prints a suite whose conditions name tasks (``tasks/humanoid.toml``) in the layout of the
paper's real-robot table (Table V): methods down, single-object and multi-object success per
speaker across, with the latencies of the run.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from s2g_bench.bench.aggregate import over_reruns, rerun_figures


def _f(x: Any, nd: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.{nd}f}"


def _pm(fig: dict, key: str) -> str:
    m, s = fig.get(key), fig.get(f"{key}_std")
    if m is None or (isinstance(m, float) and math.isnan(m)):
        return "-"
    return _f(m) if not s or fig["reruns"] < 2 else f"{_f(m)} ± {_f(s)}"


def _table(header: list[str], lines: list[list[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return out + ["| " + " | ".join(cells) + " |" for cells in lines]


def _strict(row: dict) -> dict:
    return {
        **row,
        "success": row["success_strict"],
        "steps_succeeded": row["steps_succeeded_strict"],
    }


def figures(rows: Sequence[dict]) -> dict[str, Any]:
    """S, U, H, success, targets_grasped (means over re-runs, ``_std``), ``reruns`` and ``n``
    (episodes pooled over re-runs) of one (policy, condition)'s execution rows."""
    by_rerun: dict[int, list[dict]] = {}
    for r in rows:
        by_rerun.setdefault(r["rerun"], []).append(r)
    per = [rerun_figures("execution", runs) for _, runs in sorted(by_rerun.items())]
    return {**over_reruns(per), "reruns": len(per), "n": len(rows)}


def order_figures(per_episode: Sequence[dict]) -> list[dict[str, Any]]:
    """Per (policy, condition) of the multi-object rows run under ``order = "any"``: the
    figures under each rule, ``{"policy", "condition", "any": {...}, "strict": {...}}``."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in per_episode:
        if r["metric"] == "execution" and r.get("order") == "any":
            groups.setdefault((r["policy"], r["condition"]), []).append(r)
    return [
        {
            "policy": p,
            "condition": c,
            "any": figures(rows),
            "strict": figures([_strict(r) for r in rows]),
        }
        for (p, c), rows in groups.items()
    ]


def order_lines(per_episode: Sequence[dict]) -> list[str]:
    """The report's section on the two multi-object rules (none: no lines)."""
    table = order_figures(per_episode)
    if not table:
        return []
    lines = []
    for t in table:
        a, s = t["any"], t["strict"]
        lines.append(
            [
                t["policy"],
                t["condition"],
                f"{_pm(a, 'S')} / {_pm(a, 'U')} / {_pm(a, 'H')}",
                _pm(a, "success"),
                f"{_pm(s, 'S')} / {_pm(s, 'U')} / {_pm(s, 'H')}",
                _pm(s, "success"),
                _pm(a, "targets_grasped"),
            ]
        )
    head = ["policy", "condition", "any order (S / U / H)", "any: success"]
    head += ["spoken order (S / U / H)", "strict: success", "targets grasped"]
    intro = (
        "Every named object grasped in any order within one attempt per target plus one (the "
        "paper's protocol), and in the spoken order with no miss, from the same episodes."
    )
    return ["", "## Multi-object: any order and spoken order", "", intro, "", *_table(head, lines)]


def _ci95(fig: dict) -> float:
    """Half-width of the normal 95% interval of the pooled success rate."""
    p, n = fig.get("success"), fig["n"]
    if p is None or not n or (isinstance(p, float) and math.isnan(p)):
        return float("nan")
    return 1.96 * math.sqrt(p * (1 - p) / n)


def table_v_lines(results: dict[str, Any]) -> list[str]:
    """Table V's layout for a suite whose conditions name tasks (none: no lines)."""
    suite, per_episode = results["suite"], results["per_episode"]
    conds = suite["conditions"]
    if not any(c.get("task") for c in conds):
        return []
    speakers = list(dict.fromkeys((c["voice"], c["acoustic"], c["camera"]) for c in conds))
    rows = [r for r in per_episode if r["metric"] == "execution"]
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        groups.setdefault((r["policy"], r["condition"]), []).append(r)
    head, widest = ["method"], 0.0
    for k, (v, a, _) in enumerate(speakers, 1):
        head += [f"#{k} {v} ({a}): single-object", f"#{k} multi-object"]
    head += ["[CLS] ms (median)", "grasp ms (median)"]
    lines = []
    for p in suite["policies"]:
        cells = [p]
        for v, a, c in speakers:
            for task in ("single", "multi"):
                group = groups.get((p, f"{v}/{a}/{c}/{task}"), [])
                if not group:
                    cells.append("-")
                    continue
                fig = figures(group)
                widest = max(widest, _ci95(fig))
                cell = _pm(fig, "success")
                if task == "multi" and "success_strict" in group[0]:
                    cell += f" (in order {_f(figures([_strict(r) for r in group])['success'])})"
                cells.append(cell)
        mine = [r for r in rows if r["policy"] == p]
        for key in ("cls_latency_ms", "latency_ms"):
            vals = [r[key] for r in mine if r[key] is not None]
            cells.append(_f(float(np.median(vals)), 1) if vals else "-")
        lines.append(cells)
    reruns = suite["reruns"]
    intro = (
        f"The paper's Table V in simulation: success rate, mean ± std over {reruns} re-run(s); "
        "multi-object is every named object grasped in any order from one utterance of the "
        "whole command (in parentheses: in the spoken order with no miss). Latencies: the "
        "first step of every episode of the run, to [CLS] and to the grasp. The widest 95% "
        f"interval of a cell's pooled rate is ± {_f(widest)}."
    )
    return ["", "## Table V (real-robot table, simulated)", "", intro, "", *_table(head, lines)]
