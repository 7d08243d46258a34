"""Scoring a student on a split: its [CLS] against the teacher's, and its top-1 grasps.

Speech for sample ``i`` is the sample's command spoken in ``voice`` and ``condition`` (default:
its own clean training-voice clip); images may carry seeded camera noise. The rows have the
schema of :func:`~s2g_bench.data.scoring.score_detections` (the teacher's too) plus ``cos``,
the cosine similarity of the two [CLS] embeddings, when the teacher's are given. The student and
its Whisper encoder run where the student's weights are; tokens, maps and [CLS] come back to
the CPU.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from torch.nn import functional as F

from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.data.scoring import score_detections
from s2g_bench.grasp.maps import maps_to_image_rects
from s2g_bench.sim.camera_noise import noisy_images
from s2g_bench.student.model import Student, speech_tokens
from s2g_bench.student.speech_data import sample_speech


def sample_tokens(
    student: Student,
    ds: GraspDataset,
    voice: str | None = None,
    condition: str | None = None,
    rerun: int = 0,
    progress: bool = False,
) -> torch.Tensor:
    """(N, K + 1, 384) Whisper tokens of every sample's command."""
    from tqdm import tqdm

    out = []
    for s in tqdm(
        ds.samples, desc=f"speech {voice or 'joe'}/{condition or 'clean'}", disable=not progress
    ):
        clip = sample_speech(s, voice, condition, rerun)
        out.append(speech_tokens([clip], student.student_cfg.k_utter, student.device).cpu())
    return torch.cat(out)


@torch.no_grad()
def student_outputs(
    student: Student,
    ds: GraspDataset,
    tokens: torch.Tensor,
    use_projector: bool = True,
    camera_noise: str | None = None,
    rerun: int = 0,
    batch_size: int = 32,
) -> dict[str, np.ndarray]:
    """Top-1 rectangles (N, 5) and [CLS] (N, ``cls_dim``) of every sample from its ``tokens``
    row."""
    student.eval()
    rects = np.zeros((len(ds), 5), np.float32)
    cls = torch.zeros(len(ds), student.cfg.cls_dim)
    for batch in make_loader(ds, batch_size, seed=None):
        idx = batch["index"]
        images = noisy_images(batch["images"], camera_noise, batch["scene_seeds"], rerun)
        out = student.forward_speech(images, tokens[idx], batch["image_index"], use_projector)
        rects[idx.numpy()] = maps_to_image_rects(out["maps"].cpu().numpy(), student.cfg)
        cls[idx] = out["cls"].cpu()
    return {"rects": rects, "cls": cls.numpy()}


def evaluate_student(
    student: Student,
    ds: GraspDataset,
    teacher_cls: torch.Tensor | None = None,
    voice: str | None = None,
    condition: str | None = None,
    camera_noise: str | None = None,
    rerun: int = 0,
    tokens: torch.Tensor | None = None,
) -> dict[str, Any]:
    """``per_item`` rows and S / U / H (and the mean [CLS] cosine with ``teacher_cls``)."""
    if tokens is None:
        tokens = sample_tokens(student, ds, voice, condition, rerun)
    out = student_outputs(student, ds, tokens, camera_noise=camera_noise, rerun=rerun)
    result = score_detections(out["rects"], ds)
    if teacher_cls is not None:
        cos = F.cosine_similarity(torch.from_numpy(out["cls"]), teacher_cls, dim=-1).numpy()
        for row, c in zip(result["per_item"], cos, strict=True):
            row["cos"] = round(float(c), 5)
        result["aggregated"]["cos_mean"] = float(cos.mean())
        result["aggregated"]["cos_std"] = float(cos.std())
    return result
