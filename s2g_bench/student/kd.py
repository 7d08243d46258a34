"""Knowledge distillation from the text teacher: its side of L_KD and the loss itself.

The teacher is frozen and sees clean images, so every training sample's [CLS] (and image-free
query) is computed once, before the first epoch (:class:`TeacherTargets`); L_KD is
``1 - cos(student [CLS], teacher [CLS])`` plus, with ``query_kd_weight``, the relative squared
error of the fusion's image-free query (:func:`kd_loss`), weighted by lambda_KD's off-ramp
(:func:`kd_lambda`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import torch
from torch.nn import functional as F

from s2g_bench.data.dataset import GraspDataset, make_loader

if TYPE_CHECKING:
    from s2g_bench.models.teacher import Teacher
    from s2g_bench.student.train import StudentTrainConfig


def kd_lambda(step: int, total: int, weight: float, hold: float) -> float:
    """The off-ramp: ``weight`` until ``hold * total``, then linear to 0 at ``total``."""
    start = hold * total
    if step < start:
        return weight
    return weight * max(0.0, 1.0 - (step - start) / max(1.0, total - start))


@torch.no_grad()
def teacher_query(teacher: Teacher, texts: list[str], batch: int = 256) -> torch.Tensor:
    """(len(texts), ``cls_dim``) the image-free [CLS] query of each text (no image needed)."""
    out = [
        teacher.text_query(*teacher.text_tokens(texts[i : i + batch]))
        for i in range(0, len(texts), batch)
    ]
    return torch.cat(out) if out else torch.zeros(0, teacher.cfg.cls_dim)


def query_loss(student_query: torch.Tensor, teacher_query: torch.Tensor) -> torch.Tensor:
    """Mean of ``|q_s - q_t|^2 / |q_t|^2`` over the batch, queries (B, ``cls_dim``)."""
    err = (student_query - teacher_query).pow(2).sum(-1)
    return (err / teacher_query.pow(2).sum(-1).clamp(min=1e-8)).mean()


@torch.no_grad()
def teacher_cls(
    teacher: Teacher,
    images: torch.Tensor,
    texts: list[str],
    image_index: torch.Tensor | None = None,
) -> torch.Tensor:
    """The teacher's fused [CLS] (B, ``cls_dim``) of each text with its image."""
    feats = teacher.encode_image(images)
    if image_index is not None:
        feats = [f[image_index] for f in feats]
    tokens, mask = teacher.text_tokens(texts)
    return teacher.encode_cls(feats, tokens, mask)


def teacher_cls_table(
    teacher: Teacher,
    ds: GraspDataset,
    progress: bool = False,
    texts: list[str] | None = None,
) -> torch.Tensor:
    """(len(ds), ``cls_dim``) the teacher's [CLS] of every sample's image with its own
    instruction; with ``texts``, (len(texts), ``cls_dim``) that of sample ``i``'s image with
    ``texts[i]``."""
    from tqdm import tqdm

    n = len(ds) if texts is None else len(texts)
    table = torch.zeros(n, teacher.cfg.cls_dim)
    for batch in tqdm(make_loader(ds, 64, seed=None), desc="teacher [CLS]", disable=not progress):
        keep = [j for j, i in enumerate(batch["index"].tolist()) if i < n]
        if not keep:
            continue
        ids = batch["index"][keep]
        said = (
            [batch["instructions"][j] for j in keep]
            if texts is None
            else [texts[i] for i in ids.tolist()]
        )
        table[ids] = teacher_cls(teacher, batch["images"], said, batch["image_index"][keep])
    return table


class TeacherTargets:
    """The teacher's side of L_KD for a run's batches: every train sample's and vocabulary
    command's [CLS] (and, with ``query_kd_weight`` > 0, image-free query), computed once here
    so the teacher need not be kept.

    Args:
        cfg: The run's config (``query_kd_weight``).
        teacher: The frozen teacher.
        train: The speech samples.
        vocab_texts: The KD-only commands; command ``v`` goes with train sample ``v``'s image.
        progress: Progress bars while the tables are computed.
    """

    def __init__(
        self,
        cfg: StudentTrainConfig,
        teacher: Teacher,
        train: GraspDataset,
        vocab_texts: list[str],
        progress: bool = True,
    ) -> None:
        self.cls_table = teacher_cls_table(teacher, train, progress)
        self.vocab_cls_table = teacher_cls_table(teacher, train, progress, vocab_texts)
        self.query_table = self.vocab_query_table = torch.zeros(0, teacher.cfg.cls_dim)
        if cfg.query_kd_weight:
            self.query_table = teacher_query(teacher, [s["instruction"] for s in train.samples])
            self.vocab_query_table = teacher_query(teacher, vocab_texts)

    def cls(self, batch: dict[str, Any], vocab_ids: torch.Tensor) -> torch.Tensor:
        """(B + V, ``cls_dim``) the batch's items' [CLS], then its V vocabulary commands'
        (``vocab_ids`` (V,), the vocabulary commands heard with it)."""
        return torch.cat([self.cls_table[batch["index"]], self.vocab_cls_table[vocab_ids]])

    def query(self, batch: dict[str, Any], vocab_ids: torch.Tensor) -> torch.Tensor:
        """(B + V, ``cls_dim``) the same texts' image-free [CLS] queries."""
        return torch.cat([self.query_table[batch["index"]], self.vocab_query_table[vocab_ids]])


def kd_loss(
    cls: torch.Tensor,
    target_cls: torch.Tensor,
    query: torch.Tensor | None = None,
    target_query: torch.Tensor | None = None,
    query_weight: float = 0.0,
) -> tuple[torch.Tensor, torch.Tensor | None]:
    """L_KD on [CLS] (B, ``cls_dim``): 1 - cosine, plus ``query_weight`` times
    :func:`query_loss` when queries are given.

    Returns:
        L_KD and the query term alone (None without queries).
    """
    kd = (1.0 - F.cosine_similarity(cls, target_cls, dim=-1)).mean()
    if query is None:
        return kd, None
    assert target_query is not None, "a query needs its target"
    q_kd = query_loss(query, target_query)
    return kd + query_weight * q_kd, q_kd
