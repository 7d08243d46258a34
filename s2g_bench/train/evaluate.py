"""Scoring a teacher on a split: top-1 rectangles, the success rule, S / U / H.

The output schema (as ``lerobot-eval``'s ``eval_info.json``) is
:func:`~s2g_bench.data.scoring.score_detections`': ``per_item`` rows (item, scene seed, target,
its part, category split, instruction, objects in the scene, predicted rectangle, success,
failure reason) and ``aggregated`` (S, U, H, counts, success). Evaluation is deterministic
given weights, data, ``threads`` and device: the model runs where its weights are
(``model.to("cuda")``), the batches are moved to it and the maps back.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from s2g_bench.data.dataset import GraspDataset, collate, make_loader
from s2g_bench.data.scoring import score_detections
from s2g_bench.grasp.maps import maps_to_image_rects
from s2g_bench.models.teacher import Teacher


@torch.no_grad()
def predict_split(
    model: Teacher,
    ds: GraspDataset,
    instructions: list[str] | None = None,
    batch_size: int = 32,
    progress: bool = False,
    indices: list[int] | None = None,
    camera_noise: str | None = None,
) -> np.ndarray:
    """Top-1 rectangles (N, 5) for every sample (or only ``indices``; other rows stay 0), with
    each sample's own instructions or ``instructions`` (one per sample of ``ds``), on images
    with seeded ``camera_noise`` (a preset name; the same pixels the students see)."""
    from tqdm import tqdm

    from s2g_bench.sim.camera_noise import noisy_images

    model.eval()
    preds = np.zeros((len(ds), 5), np.float32)
    loader = make_loader(ds, batch_size, seed=None)
    if indices is not None:
        keep = set(indices)
        assert loader.batch_sampler is not None  # make_loader always passes one
        batches = [[i for i in b if i in keep] for b in loader.batch_sampler]
        loader = torch.utils.data.DataLoader(
            ds, batch_sampler=[b for b in batches if b], collate_fn=collate
        )
    for batch in tqdm(loader, disable=not progress, desc="predict"):
        idx = batch["index"].numpy()
        texts = batch["instructions"] if instructions is None else [instructions[i] for i in idx]
        tokens, mask = model.text_tokens(texts)
        images = noisy_images(batch["images"], camera_noise, batch["scene_seeds"])
        maps = model(images, tokens, mask, image_index=batch["image_index"])["maps"]
        preds[idx] = maps_to_image_rects(maps.cpu().numpy(), model.cfg)
    return preds


def evaluate_model(
    model: Teacher, ds: GraspDataset, progress: bool = False, camera_noise: str | None = None
) -> dict[str, Any]:
    """``per_item`` rows and S / U / H of ``model`` on ``ds`` (with seeded ``camera_noise``)."""
    preds = predict_split(model, ds, progress=progress, camera_noise=camera_noise)
    return score_detections(preds, ds)
