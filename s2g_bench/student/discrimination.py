"""Within-scene discrimination: does the student's [CLS] pick the named object from the others?

The [CLS] cosine to the teacher's says how close the student's embedding is, not whether it
is close in the direction that matters: the teacher's [CLS] for "grasp the mug" and for "grasp
the bowl" on the same table are themselves near (cosine ~0.98), so a student can sit at 0.98
from both and still point at the wrong object. For item ``i`` whose scene holds other object
categories, each *rival* is the teacher's [CLS] of the same image with the same instruction,
the object phrase swapped for the rival's name ("grasp the bowl by its handle" for "grasp the
mug by its handle"), so nothing but the object differs. The item's discrimination is the share
of its rivals that the student's [CLS] is farther from than from the teacher's [CLS] of the true
instruction; ``discrimination_all`` is the share of items that beat every rival; ``margin`` is
the mean of cos(true) - max cos(rival). Items alone in their scene are left out.

:func:`spearman` ranks voices by a figure and by detection H (the correlation ``diagnose``
reports, so a drop in the grasp shows up in the embedding before anyone runs the benchmark).
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np
import torch
from torch.nn import functional as F

from s2g_bench.data.dataset import GraspDataset
from s2g_bench.models.teacher import Teacher
from s2g_bench.sim.catalog import category_info
from s2g_bench.student.kd import teacher_cls_table


def swap_object(text: str, target: str, other: str) -> str:
    """``text`` with its first phrase naming category ``target`` replaced by ``other``'s
    display name (``text`` unchanged when no phrase of ``target`` is found)."""
    name = category_info(other).display_name
    for phrase in sorted(category_info(target).phrases, key=len, reverse=True):
        found = re.search(rf"\b{re.escape(phrase)}\b", text)
        if found:
            return text[: found.start()] + name + text[found.end() :]
    return text


def rival_texts(ds: GraspDataset) -> list[list[str]]:
    """Per sample, its instruction naming each other object category of its scene instead."""
    out = []
    for s in ds.samples:
        others = dict.fromkeys(c for c in ds.scene_objects[s["scene"]] if c != s["target"])
        out.append([swap_object(s["instruction"], s["target"], c) for c in others])
    return out


def rival_table(
    teacher: Teacher, ds: GraspDataset, progress: bool = False
) -> tuple[torch.Tensor, np.ndarray]:
    """The teacher's [CLS] of every sample's image with each rival text.

    Returns:
        ``(table, mask)``: (N, R, ``cls_dim``) and (N, R) bool, R the most rivals a sample has
        (rows past a sample's own rivals are masked out).
    """
    texts = rival_texts(ds)
    rounds = max((len(t) for t in texts), default=0)
    table = torch.zeros(len(ds), rounds, teacher.cfg.cls_dim)
    mask = np.zeros((len(ds), rounds), bool)
    for r in range(rounds):
        said = [
            t[r] if r < len(t) else s["instruction"] for t, s in zip(texts, ds.samples, strict=True)
        ]
        table[:, r] = teacher_cls_table(teacher, ds, progress, said)
        mask[:, r] = [r < len(t) for t in texts]
    return table, mask


def discrimination(
    student_cls: np.ndarray, teacher_cls: torch.Tensor, rivals: torch.Tensor, mask: np.ndarray
) -> dict[str, Any]:
    """Per-item and mean discrimination of ``student_cls`` (N, D) against the true teacher
    [CLS] (N, D) and the rivals (N, R, D) with their ``mask`` (N, R)."""
    s = torch.from_numpy(np.asarray(student_cls, np.float32))
    true = F.cosine_similarity(s, teacher_cls, dim=-1).numpy()  # (N,)
    rival = F.cosine_similarity(s[:, None], rivals, dim=-1).numpy()  # (N, R)
    has = mask.any(axis=1)
    beaten = (true[:, None] > rival) & mask
    share = np.where(has, beaten.sum(1) / np.maximum(mask.sum(1), 1), np.nan)
    worst = np.where(mask, rival, -np.inf).max(axis=1, initial=-np.inf)
    return {
        "discrimination": float(np.nanmean(share)) if has.any() else float("nan"),
        "discrimination_all": float(np.mean(beaten.sum(1)[has] == mask.sum(1)[has]))
        if has.any()
        else float("nan"),
        "margin": float(np.mean(true[has] - worst[has])) if has.any() else float("nan"),
        "items": int(has.sum()),
        "per_item": share,
    }


def spearman(x: list[float], y: list[float]) -> float | None:
    """Spearman's rank correlation of ``x`` and ``y`` (None for fewer than 3 finite pairs or a
    constant side)."""
    from scipy.stats import spearmanr

    pairs = [(a, b) for a, b in zip(x, y, strict=True) if np.isfinite(a) and np.isfinite(b)]
    if len(pairs) < 3 or len({a for a, _ in pairs}) < 2 or len({b for _, b in pairs}) < 2:
        return None
    rho = spearmanr([a for a, _ in pairs], [b for _, b in pairs]).statistic
    return float(rho)
