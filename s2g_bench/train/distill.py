"""Distilling trained teachers' maps into a new teacher (``train-teacher --distill-from``).

The average of two separately trained teachers' maps (RGB and RGB-D) grasped the named object
more often than either network (benchmarks/TEACHER-EXPERIMENTS.md, "The RGB and RGB-D teachers
together"), but it is two networks with two [CLS] embeddings, and the students distil one.
Distillation asks one network to match that average on the train split as well as the ground
truth, as Hinton et al. (2015) compress an ensemble into a single model: the average's soft
target masks also say how much each *other* object looks like the one named, which the dataset's
one-hot masks never do.

:func:`ensemble_targets` computes the members' mean maps once, before training, on the clean,
unmirrored train images; a mirrored training scene gets them mirrored
(:func:`~s2g_bench.data.augment.mirror_grasp_maps`), since the commands never name sides.

On the train split every name is a seen one, and the average's lead was on unseen names. With
``distill_novel`` (:func:`novel_instructions`) a share of the training samples is also asked
about a word from MiniLM's vocabulary that names no category of the benchmark, seen or unseen,
and trained toward how the members read that word on that scene: their reading of names they
were never taught, which is what the average did better.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
import torch.nn.functional as F

from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.errors import ConfigError
from s2g_bench.models.teacher import Teacher

TARGET_CHANNELS = 5  # quality (gated), cos 2theta, sin 2theta, width, target-mask probability


def check_members(student: Teacher, members: Sequence[Teacher]) -> None:
    """Raises :class:`ConfigError` unless every member can teach ``student``: the same crop
    and map scale (so their maps are the student's pixels), language in all of them, and a
    target-mask head wherever the student has one."""
    if not members:
        raise ConfigError("distillation needs at least one teacher to distil from")
    if not student.cfg.use_language:
        raise ConfigError("a no-language model cannot distil teachers that read the words")
    for k, m in enumerate(members):
        if tuple(m.cfg.crop) != tuple(student.cfg.crop) or m.cfg.map_scale != student.cfg.map_scale:
            raise ConfigError(f"distillation teacher {k} has another crop or map scale")
        if not m.cfg.use_language:
            raise ConfigError(f"distillation teacher {k} has no language path")
        if student.cfg.mask_head and not m.cfg.mask_head:
            raise ConfigError(f"distillation teacher {k} has no target-mask head to distil")


def novel_instructions(count: int, words: Sequence[str], seed: int) -> list[str]:
    """``count`` commands "grasp the WORD", the words drawn with replacement from ``words`` by
    ``seed``: one per training sample, fixed for the run."""
    if not words:
        raise ConfigError("no novel words left to ask about")
    picks = np.random.default_rng([seed, 3]).integers(len(words), size=count)
    return [f"grasp the {words[k]}" for k in picks]


@torch.no_grad()
def ensemble_targets(
    members: Sequence[Teacher],
    data: str,
    split: str,
    limit: int | None = None,
    instructions: Sequence[str] | None = None,
) -> torch.Tensor:
    """The members' mean outputs on every sample of a split, in the dataset's sample order.

    Each member reads its own input (RGB, or RGB-D when it was trained on depth) and the
    sample's text.

    Args:
        members: Teachers in eval mode, sharing crop and map scale (:func:`check_members`).
        data: Dataset folder; ``split`` and ``limit`` as :class:`GraspDataset`'s.
        instructions: One text per sample to ask in place of the dataset's own.

    Returns:
        (N, 5, h, w) float16: the mean gated quality, cos 2theta, sin 2theta and width maps,
        and the mean target-mask probability (channel 4; zeros for members without a mask
        head, whose students then get no mask target).
    """
    out: torch.Tensor | None = None
    for member in members:
        cfg = member.cfg
        ds = GraspDataset(data, split, cfg.crop, cfg.map_scale, limit, cfg.depth)
        if instructions is not None and len(instructions) != len(ds):
            raise ConfigError(f"{len(instructions)} instructions for {len(ds)} samples")
        for batch in make_loader(ds, 32, seed=None):
            texts = batch["instructions"]
            if instructions is not None:
                texts = [instructions[i] for i in batch["index"].tolist()]
            tokens, mask = member.text_tokens(texts)
            result = member(batch["images"], tokens, mask, image_index=batch["image_index"])
            maps = result["maps"]
            if out is None:
                out = torch.zeros((len(ds), TARGET_CHANNELS, *maps.shape[-2:]))
            idx = batch["index"]
            out[idx, :4] += maps
            if "mask" in result:
                out[idx, 4] += torch.sigmoid(result["mask"])
    assert out is not None
    return (out / len(members)).half()


def distill_loss(
    out: dict[str, torch.Tensor], targets: torch.Tensor, maps: torch.Tensor
) -> torch.Tensor:
    """How far a teacher's forward ``out`` is from the members' mean ``targets`` (B, 5, h, w).

    Quality: squared error over every pixel, the ground truth's positives (of ``maps``
    (B, 4, h, w)) weighted as in :func:`~s2g_bench.train.teacher.map_loss`. cos, sin and width:
    squared error weighted by the members' quality, where their angles and widths mean
    something. Target mask: binary cross-entropy against the members' mean probability (for a
    model with a mask head).
    """
    from s2g_bench.train.teacher import POSITIVE_WEIGHT

    targets = targets.float()
    pred = out["maps"]
    weight = 1.0 + (POSITIVE_WEIGHT - 1.0) * (maps[:, 0] > 0).float()
    quality = ((pred[:, 0] - targets[:, 0]).pow(2) * weight).mean()
    confidence = targets[:, 0].clamp(0.0, 1.0)
    rest = (pred[:, 1:4] - targets[:, 1:4]).pow(2).sum(1) * confidence
    loss = quality + rest.sum() / confidence.sum().clamp(min=1.0)
    if "mask" in out:
        loss = loss + F.binary_cross_entropy_with_logits(out["mask"], targets[:, 4])
    return loss
