"""``report.md`` and its PNG plots from an evaluation's results.

Tables, paper style: per metric, policies down and conditions across with ``S / U / H`` (mean
+- std over re-runs), or for a grid of many conditions one voice x acoustic matrix of H
(detection) or success (execution) per policy; a long table with every figure; latencies (median and p95 from speech or
text to [CLS] and to the grasp); detection throughput (items per second, one at a time and
batched); execution failures. Plots: H (detection) and success
(execution) per policy and condition, and latency per policy.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

MAX_COLUMNS = 4  # conditions a paper-style table spreads across; more make per-policy matrices


def _f(x: Any, nd: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.{nd}f}" if isinstance(x, float) else str(x)


def _pm(row: dict, key: str) -> str:
    m, s = row.get(key), row.get(f"{key}_std")
    if m is None:
        return "-"
    return _f(m) if not s or row["reruns"] < 2 else f"{_f(m)} ± {_f(s)}"


def _table(header: list[str], lines: list[list[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return out + ["| " + " | ".join(cells) + " |" for cells in lines]


def _matrix_tables(rows: list[dict], metric: str, policies: list[str], key: str) -> list[str]:
    """Per policy, voices (and camera levels) down and acoustic conditions across: ``key``."""
    rows = [r for r in rows if r["metric"] == metric]
    acoustic = list(dict.fromkeys(r["acoustic"] for r in rows))
    heads = list(dict.fromkeys((r["voice"], r["camera"]) for r in rows))
    out: list[str] = []
    for p in policies:
        by = {(r["voice"], r["camera"], r["acoustic"]): r for r in rows if r["policy"] == p}
        if not by:
            continue
        lines = [
            [f"{v} ({c})", *[_pm(by[(v, c, a)], key) if (v, c, a) in by else "-" for a in acoustic]]
            for v, c in heads
        ]
        out += ["", f"**{p}** ({key})", "", *_table(["voice (camera)", *acoustic], lines)]
    return out[1:]  # no blank line before the first


def _tier_table(rows: list[dict], metric: str, policies: list[str], key: str) -> list[str]:
    """Per policy, ``key`` averaged over each voice tier's voices (``speech.voice_bank``'s sets:
    training, near, far...): clean, and over every acoustic condition; none for one tier."""
    from s2g_bench.speech.voices import get_voice

    rows = [r for r in rows if r["metric"] == metric and r.get(key) is not None]
    tier = {v: get_voice(v).split for v in {r["voice"] for r in rows}}
    tiers = [t for t in ("training", "diverse", "near", "far", "user") if t in tier.values()]
    if len(tiers) < 2:
        return []

    def mean(values: list[float]) -> float | None:
        kept = [x for x in values if not math.isnan(x)]
        return sum(kept) / len(kept) if kept else None

    lines = []
    for p in policies:
        mine = [r for r in rows if r["policy"] == p]
        cells = [p]
        for t in tiers:
            every = [r[key] for r in mine if tier[r["voice"]] == t]
            clean = [r[key] for r in mine if tier[r["voice"]] == t and r["acoustic"] == "clean"]
            cells.append(f"{_f(mean(clean))} / {_f(mean(every))}" if every else "-")
        lines.append(cells)
    title = f"**By voice tier** ({key}: clean / every acoustic condition, mean over the voices)"
    return ["", title, "", *_table(["policy", *tiers], lines)]


def _paper_table(rows: list[dict], metric: str, policies: list[str], conds: list[str]) -> list[str]:
    by = {(r["policy"], r["condition"]): r for r in rows if r["metric"] == metric}
    lines = []
    for p in policies:
        cells = [p, _f(next((r["speech_samples"] for r in rows if r["policy"] == p), None))]
        for c in conds:
            r = by.get((p, c))
            cells.append("-" if r is None else f"{_pm(r, 'S')} / {_pm(r, 'U')} / {_pm(r, 'H')}")
        lines.append(cells)
    return _table(["policy", "speech samples", *[f"{c} (S / U / H)" for c in conds]], lines)


def _plot_bars(rows: list[dict], metric: str, key: str, path: Path, ylabel: str) -> bool:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    rows = [r for r in rows if r["metric"] == metric and r.get(key) is not None]
    if not rows:
        return False
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    conds = list(dict.fromkeys(r["condition"] for r in rows))
    by = {(r["policy"], r["condition"]): r for r in rows}
    width = 0.8 / len(conds)
    fig, ax = plt.subplots(figsize=(max(6, 1.2 * len(policies) * max(1, len(conds) / 2)), 4))
    x = np.arange(len(policies))
    for k, c in enumerate(conds):
        vals = [by.get((p, c), {}).get(key) for p in policies]
        errs = [by.get((p, c), {}).get(f"{key}_std") for p in policies]
        ax.bar(
            x + (k - (len(conds) - 1) / 2) * width,
            [np.nan if v is None else v for v in vals],
            width,
            yerr=[0 if e is None else e for e in errs],
            label=c,
            capsize=2,
        )
    ax.set_xticks(x, policies, rotation=20, ha="right")
    ax.set_ylim(0, 1.05)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7, ncol=max(1, len(conds) // 8))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def _plot_latency(latency: list[dict], path: Path) -> bool:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in latency if r.get("latency_ms_median") is not None]
    if not rows:
        return False
    labels = [f"{r['policy']}\n{r['metric']}" for r in rows]
    fig, ax = plt.subplots(figsize=(max(6, 0.9 * len(rows)), 4))
    med = [r["latency_ms_median"] for r in rows]
    p95 = [r["latency_ms_p95"] for r in rows]
    ax.bar(range(len(rows)), med, label="to grasp, median")
    ax.scatter(range(len(rows)), p95, color="k", marker="_", s=200, label="to grasp, p95", zorder=3)
    cls = [r.get("cls_latency_ms_median") for r in rows]
    ax.scatter(
        range(len(rows)),
        [float("nan") if c is None else c for c in cls],
        color="tab:orange",
        marker="o",
        label="to [CLS], median",
        zorder=3,
    )
    ax.set_yscale("log")
    ax.set_xticks(range(len(rows)), labels, rotation=30, ha="right", fontsize=7)
    ax.set_ylabel("milliseconds")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def _throughput_table(latency: list[dict]) -> list[str]:
    """Detection items per second per policy, one at a time and batched (none: no table)."""
    rows = [r for r in latency if r["metric"] == "detection" and r.get("items_per_s")]
    if not rows:
        return []

    def ratio(r: dict) -> str:
        one, many = r.get("single_items_per_s"), r.get("batched_items_per_s")
        return f"{many / one:.2f}x" if one and many else "-"

    head = ["policy", "items", "batched", "items/s one at a time", "items/s batched", "ratio"]
    lines = [
        [
            r["policy"],
            str(r["n"]),
            str(r["batched_items"]),
            _f(r["single_items_per_s"], 1),
            _f(r["batched_items_per_s"], 1),
            ratio(r),
        ]
        for r in rows
    ]
    intro = "Wall time of the policy's calls (a batched call's shared by its items), per item."
    return ["", "## Detection throughput", "", intro, "", *_table(head, lines)]


def write_report(
    results: dict[str, Any], out: str | Path, run: dict[str, Any] | None = None
) -> Path:
    """Writes ``out/report.md`` and its PNGs from a ``results.json`` dict; returns the path."""
    out = Path(out)
    suite, rows, latency = results["suite"], results["aggregated"], results["latency"]
    policies = list(suite["policies"])
    conds = [c["name"] for c in suite["conditions"]]
    lines = [f"# s2g-bench: suite `{suite['name']}`", "", suite.get("description", ""), ""]
    lines.append(
        f"Re-runs: {suite['reruns']} (seed {suite['seed']}). Detection: first "
        f"{suite['detection']['items']} test samples. Execution: {suite['execution']['env']}, "
        f"{suite['execution']['episodes']} episodes per object split "
        f"({', '.join(suite['execution']['object_splits'])}). Conditions are "
        "voice/acoustic/camera noise."
    )
    if run:
        lines += ["", "Run: " + ", ".join(f"{k} {v}" for k, v in run.items()) + "."]
    for metric, title, key, label in (
        ("detection", "Detection (top-1 rectangle on the test split)", "H", "H"),
        ("execution", "Execution (physical grasp in the env)", "success", "success rate"),
    ):
        if not any(r["metric"] == metric for r in rows):
            continue
        lines += ["", f"## {title}", ""]
        if len(conds) <= MAX_COLUMNS:
            lines += _paper_table(rows, metric, policies, conds)
        else:  # a grid of voices x rooms: one matrix per policy reads better than 45 columns
            lines += _matrix_tables(rows, metric, policies, key)
            lines += _tier_table(rows, metric, policies, key)
        png = f"{metric}.png"
        if _plot_bars(rows, metric, key, out / png, label):
            lines += ["", f"![{metric} {label}]({png})"]
    from s2g_bench.bench.tables import order_lines, table_v_lines

    lines += table_v_lines(results) + order_lines(results["per_episode"])
    lines += ["", "## Every figure", ""]
    head = ["metric", "policy", "condition", "n seen", "n unseen", "S", "U", "H", "success"]
    head += ["grasp ms (median)", "failures"]
    lines += _table(
        head,
        [
            [
                r["metric"],
                r["policy"],
                r["condition"],
                str(r["n_seen"]),
                str(r["n_unseen"]),
                _pm(r, "S"),
                _pm(r, "U"),
                _pm(r, "H"),
                _pm(r, "success"),
                _f(r["latency_ms_median"], 1),
                ", ".join(f"{k} {v}" for k, v in r["failures"].items()) or "-",
            ]
            for r in rows
        ],
    )
    lines += ["", "## Latency (ms, every condition and re-run, timed side by side)", ""]
    lines += _table(
        ["policy", "metric", "n", "[CLS] median", "[CLS] p95", "grasp median", "grasp p95"],
        [
            [
                r["policy"],
                r["metric"],
                str(r["n"]),
                _f(r["cls_latency_ms_median"], 1),
                _f(r["cls_latency_ms_p95"], 1),
                _f(r["latency_ms_median"], 1),
                _f(r["latency_ms_p95"], 1),
            ]
            for r in latency
        ],
    )
    if _plot_latency(latency, out / "latency.png"):
        lines += ["", "![latency](latency.png)"]
    lines += _throughput_table(latency)
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
