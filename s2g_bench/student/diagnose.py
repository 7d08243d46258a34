"""``s2g-bench diagnose``: how well the student's [CLS] matches the teacher's, as in the paper.

On a split's samples it compares the teacher's [CLS] (true text) with the student's under three
variants: without the trained projector (raw Whisper tokens into the fusion), with it on the
sample's own speech (matched), and with it on the speech of another sample whose command names
a different object (shuffled: a rephrasing of the same object's command, "pick up the mug" for
"grasp the mug", is no mismatch, and its teacher [CLS] is nearly the same); it reports mean/std
cosine similarity, the share of samples where matched beats shuffled (also per seen / unseen
category), the teacher's own [CLS] margin between the true and the shuffled command
(:func:`teacher_margin`), and the within-scene discrimination of the matched [CLS]
(:mod:`~s2g_bench.student.discrimination`: is it nearer the teacher's for the named object than
for each other object of the image). Per voice and acoustic condition it reports the matched
cosine, the discrimination and the student's detection S / U / H on the same items, each
voice's tier for this student (``training``, ``near`` or ``far``, from the voices it was trained
on: :func:`~s2g_bench.speech.voices.tier_of`), the figures averaged per tier, and per condition
the Spearman rank correlation across voices of the cosine and of the discrimination with H. It
writes ``diagnose.json`` and four PNGs: the KDE of the three variants, a t-SNE of teacher /
unprojected / projected embeddings, one KDE per acoustic condition with a curve per voice, and
H against cosine and against discrimination, a point per voice.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch.nn import functional as F

from s2g_bench.data.dataset import GraspDataset
from s2g_bench.data.scoring import score_detections
from s2g_bench.models.teacher import Teacher
from s2g_bench.student.discrimination import discrimination, rival_table, spearman
from s2g_bench.student.evaluate import sample_tokens, student_outputs
from s2g_bench.student.kd import teacher_cls_table
from s2g_bench.student.model import Student


def shuffled_order(keys: Sequence[str], seed: int = 0) -> np.ndarray:
    """A permutation sending each sample to one with a different key (when one exists)."""
    rng = np.random.default_rng(seed)
    n = len(keys)
    order = rng.permutation(n)
    for i in range(n):
        if keys[order[i]] == keys[i]:
            for j in rng.permutation(n):
                if keys[j] != keys[i] and keys[order[j]] != keys[j] and keys[order[i]] != keys[j]:
                    order[i], order[j] = order[j], order[i]
                    break
    return order


def teacher_margin(
    teacher: Teacher,
    ds: GraspDataset,
    t_cls: torch.Tensor,
    order: np.ndarray,
    matched: np.ndarray,
    shuffled: np.ndarray,
    progress: bool = False,
) -> dict[str, Any]:
    """How far the teacher's own [CLS] moves when the shuffled command replaces the true one.

    The margin ``1 - cos(teacher [CLS] with the shuffled text, with the true text)`` (per
    item) is the room the student's matched error ``1 - matched`` has: a student output on the
    shuffled speech near the teacher's shuffled-text [CLS] beats a matched one farther away.

    Args:
        teacher: The frozen teacher.
        ds: The split.
        t_cls: (N, 384) the teacher's [CLS] with the true texts.
        order: (N,) the shuffled permutation.
        matched: (N,) the student's matched cosine.
        shuffled: (N,) its shuffled cosine.
        progress: A progress bar.

    Returns:
        The margin's median over all items, over those matched beats shuffled on (won) and
        over the others (lost), their count, and the share of items whose matched error
        exceeds the margin.
    """
    texts = [ds.samples[j]["instruction"] for j in order]
    t_shuffled = teacher_cls_table(teacher, ds, progress, texts)
    margin = 1.0 - F.cosine_similarity(t_shuffled, t_cls, dim=-1).numpy()
    won = matched > shuffled
    return {
        "median": float(np.median(margin)),
        "median_won": float(np.median(margin[won])) if won.any() else None,
        "median_lost": float(np.median(margin[~won])) if (~won).any() else None,
        "lost": int((~won).sum()),
        "matched_error_exceeds_margin": float(np.mean(1.0 - matched > margin)),
    }


def _stats(cos: np.ndarray) -> dict[str, float]:
    return {
        "mean": float(cos.mean()),
        "std": float(cos.std()),
        "min": float(cos.min()),
        "n": int(cos.size),
    }


def _cos(a: np.ndarray, b: torch.Tensor) -> np.ndarray:
    return F.cosine_similarity(torch.from_numpy(a), b, dim=-1).numpy()


def diagnose(
    student: Student,
    teacher: Teacher,
    ds: GraspDataset,
    out: Path,
    voices: Sequence[str] = (),
    conditions: Sequence[str] = (),
    grid_limit: int = 100,
    progress: bool = True,
    trained_on: Sequence[str] = ("joe",),
) -> dict[str, Any]:
    """Runs the diagnosis on ``ds`` (clean training voice) and a voice x condition grid on its
    first ``grid_limit`` samples; writes ``out/diagnose.json`` and the plots; returns the JSON.

    ``trained_on`` (voice names or sets) are the voices the student was trained on: they place
    each voice of the grid in its tier."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t_cls = teacher_cls_table(teacher, ds, progress)
    tokens = sample_tokens(student, ds, progress=progress)
    order = shuffled_order([s["target"] for s in ds.samples])
    raw = student_outputs(student, ds, tokens, use_projector=False)["cls"]
    matched = student_outputs(student, ds, tokens)["cls"]
    shuffled = student_outputs(student, ds, tokens[torch.from_numpy(order)])["cls"]
    raw_shuffled = student_outputs(
        student, ds, tokens[torch.from_numpy(order)], use_projector=False
    )["cls"]
    cos = {
        "unprojected": _cos(raw, t_cls),
        "matched": _cos(matched, t_cls),
        "shuffled": _cos(shuffled, t_cls),
    }
    rivals, rival_mask = rival_table(teacher, ds, progress)
    clean = {k: _stats(v) for k, v in cos.items()}
    disc = discrimination(matched, t_cls, rivals, rival_mask)
    clean["matched"].update({k: v for k, v in disc.items() if k != "per_item"})
    result: dict[str, Any] = {
        "split": ds.split,
        "samples": len(ds),
        "clean_training_voice": clean,
        "matched_beats_shuffled": float(np.mean(cos["matched"] > cos["shuffled"])),
        # the same comparison before projection (the paper: 50.7%)
        "unprojected_matched_beats_shuffled": float(
            np.mean(cos["unprojected"] > _cos(raw_shuffled, t_cls))
        ),
        "teacher_margin": teacher_margin(
            teacher, ds, t_cls, order, cos["matched"], cos["shuffled"], progress
        ),
    }
    splits = np.array([s["category_split"] for s in ds.samples])
    result["by_category_split"] = {
        name: {
            "samples": int((splits == name).sum()),
            "matched_mean": float(cos["matched"][splits == name].mean()),
            "shuffled_mean": float(cos["shuffled"][splits == name].mean()),
            "matched_beats_shuffled": float(
                np.mean(cos["matched"][splits == name] > cos["shuffled"][splits == name])
            ),
        }
        for name in ("seen", "unseen")
        if (splits == name).any()
    }

    grid: dict[str, dict[str, dict[str, Any]]] = {}
    sub = GraspDataset(ds.root, ds.split, ds.crop, ds.map_scale, min(grid_limit, len(ds)))
    n = len(sub)
    for voice in voices:
        for condition in conditions:
            tok = sample_tokens(student, sub, voice, condition, progress=progress)
            outputs = student_outputs(student, sub, tok)
            c = _cos(outputs["cls"], t_cls[:n])
            d = discrimination(outputs["cls"], t_cls[:n], rivals[:n], rival_mask[:n])
            det = score_detections(outputs["rects"], sub)["aggregated"]
            grid.setdefault(voice, {})[condition] = {
                **_stats(c),
                **{k: v for k, v in d.items() if k != "per_item"},
                **{k: det[k] for k in ("S", "U", "H", "success")},
                "values": [round(float(x), 4) for x in c],
            }
    if grid:
        cells = [(v, c, s["mean"]) for v, row in grid.items() for c, s in row.items()]
        worst = min(cells, key=lambda t: t[2])
        keep = ["mean", "std", "min", "n", "discrimination", "discrimination_all", "margin"]
        keep += ["items", "S", "U", "H", "success"]
        result["grid"] = {
            v: {c: {k: s[k] for k in keep} for c, s in row.items()} for v, row in grid.items()
        }
        result["worst_cell"] = {"voice": worst[0], "condition": worst[1], "mean": worst[2]}
        result.update(by_tier(result["grid"], trained_on))
    _plots(out, cos, t_cls.numpy(), raw, matched, grid)
    if grid:
        _plot_prediction(out, result["grid"])
    (out / "diagnose.json").write_text(json.dumps(result, indent=1) + "\n")
    return result


def by_tier(
    grid: dict[str, dict[str, dict[str, Any]]], trained_on: Sequence[str]
) -> dict[str, Any]:
    """Each voice's tier, the grid's figures averaged per tier and condition, and per
    condition (and over every cell) the Spearman correlation across voices of the cosine and
    of the discrimination with H and with the success rate."""
    from s2g_bench.speech.voices import get_voice, resolve_voices, tier_of

    heard = resolve_voices(trained_on)
    tiers = {v: tier_of(v, heard) for v in grid}
    conditions = list(dict.fromkeys(c for row in grid.values() for c in row))
    figures = ("mean", "discrimination", "H", "success")
    per_tier: dict[str, dict[str, dict[str, Any]]] = {}
    correlation: dict[str, dict[str, Any]] = {}
    for condition in conditions:
        cells = {v: row[condition] for v, row in grid.items() if condition in row}
        for tier in dict.fromkeys(tiers[v] for v in cells):
            members = [v for v in cells if tiers[v] == tier]
            per_tier.setdefault(condition, {})[tier] = {
                "voices": members,
                **{f: _nanmean([cells[v][f] for v in members]) for f in figures},
            }
        correlation[condition] = _correlation(list(cells.values()))
    correlation["every_cell"] = _correlation([s for row in grid.values() for s in row.values()])
    voices = {
        v: {"tier": t, "engine": get_voice(v).engine, "set": get_voice(v).split}
        for v, t in tiers.items()
    }
    return {
        "trained_on": list(heard),
        "voices": voices,
        "tiers": per_tier,
        "correlation": correlation,
    }


def _nanmean(values: list[float]) -> float:
    """The mean of the finite values (NaN for none: H is NaN without unseen items)."""
    kept = [float(x) for x in values if np.isfinite(x)]
    return float(np.mean(kept)) if kept else float("nan")


def _correlation(cells: list[dict[str, Any]]) -> dict[str, Any]:
    """Spearman's rho across ``cells`` of the cosine and the discrimination figures with H and with the
    success rate (every item, seen and unseen: less noisy than H on a few hundred items)."""
    out: dict[str, Any] = {"cells": len(cells)}
    for figure in ("H", "success"):
        ys = [c[figure] for c in cells]
        out[f"cosine_vs_{figure}"] = spearman([c["mean"] for c in cells], ys)
        for x in ("discrimination", "discrimination_all", "margin"):
            out[f"{x}_vs_{figure}"] = spearman([c[x] for c in cells], ys)
    return out


def _plot_prediction(out: Path, grid: dict[str, dict[str, dict[str, Any]]]) -> None:
    """H against the cosine and against the discrimination, a point per voice and condition."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(8, 3.5), sharey=True)
    for ax, key, label in zip(
        axes, ("mean", "discrimination"), ("[CLS] cosine", "discrimination"), strict=True
    ):
        for voice, row in grid.items():
            xs = [s[key] for s in row.values()]
            ax.scatter(xs, [s["H"] for s in row.values()], s=12, label=voice)
        ax.set_xlabel(label)
    axes[0].set_ylabel("detection H")
    axes[1].legend(fontsize=5, ncol=2)
    fig.tight_layout()
    fig.savefig(out / "predicts_h.png", dpi=120)
    plt.close(fig)


def _plots(
    out: Path,
    cos: dict[str, np.ndarray],
    teacher: np.ndarray,
    raw: np.ndarray,
    matched: np.ndarray,
    grid: dict[str, dict[str, dict[str, Any]]],
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy.stats import gaussian_kde
    from sklearn.manifold import TSNE

    xs = np.linspace(-0.2, 1.0, 400)
    colors = {"unprojected": "gray", "matched": "tab:blue", "shuffled": "tab:orange"}
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for name, values in cos.items():
        if np.ptp(values) > 0:
            ax.plot(
                xs,
                gaussian_kde(values)(xs),
                color=colors[name],
                label=f"{name} ({values.mean():.3f})",
            )
    ax.set_xlabel("cosine similarity to the teacher's [CLS]")
    ax.set_ylabel("density")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "kde.png", dpi=120)
    plt.close(fig)

    n = min(300, len(teacher))
    pts = np.concatenate([teacher[:n], raw[:n], matched[:n]])
    emb = TSNE(
        n_components=2, perplexity=min(30.0, (len(pts) - 1) / 3), init="pca", random_state=0
    ).fit_transform(pts)
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    for k, (name, color) in enumerate(
        [("teacher", "tab:green"), ("unprojected", "gray"), ("projected", "tab:blue")]
    ):
        xy = emb[k * n : (k + 1) * n]
        ax.scatter(xy[:, 0], xy[:, 1], s=5, color=color, label=name, alpha=0.6)
    ax.legend()
    ax.set_xticks([])
    ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(out / "tsne.png", dpi=120)
    plt.close(fig)

    if grid:
        conditions = list(next(iter(grid.values())))
        fig, axes = plt.subplots(
            1, len(conditions), figsize=(3.2 * len(conditions), 3), sharey=True
        )
        for ax, condition in zip(np.atleast_1d(axes), conditions, strict=True):
            for voice, row in grid.items():
                values = np.asarray(row[condition]["values"])
                style = {"color": "black", "linestyle": ":"} if voice == "joe" else {}
                if np.ptp(values) > 0:
                    ax.plot(xs, gaussian_kde(values)(xs), label=voice, **style)
            ax.set_title(condition)
            ax.set_xlabel("cosine similarity")
        np.atleast_1d(axes)[0].legend(fontsize=6)
        fig.tight_layout()
        fig.savefig(out / "kde_voices_conditions.png", dpi=120)
        plt.close(fig)
