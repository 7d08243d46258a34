"""PyTorch access to a generated dataset: samples, training maps and scene-grouped batches.

A :class:`GraspDataset` loads a split's shards into memory (the 12K-sample train split at
224x224 is ~0.5 GB of RGB), each checked against the manifest's sha256 first
(:func:`~s2g_bench.data.verify.read_shard`: 0.9 ms of hashing per 500-sample shard of 1.9 MB,
~2% of its 36-48 ms load on one AMD EPYC core), so a corrupt, truncated or swapped shard raises a
:class:`~s2g_bench.errors.DataError` that names it instead of loading as other data. Item ``i`` is one sample: the scene's image, the instruction, the
training maps of its target (the named part's rectangles when the instruction names a part,
else all of the object's), the target's mask at map resolution and every rectangle of the
target for the metric. Several samples share a scene; :func:`scene_batches` groups them so the
encoder runs once per image and the batch holds the same image under different instructions.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any, cast

import cv2
import numpy as np
import torch

from s2g_bench.data.generate import SPLITS, DataConfig, shard_names
from s2g_bench.data.label_completion import complete_labels
from s2g_bench.data.verify import read_manifest, read_shard
from s2g_bench.errors import ConfigError
from s2g_bench.grasp.maps import rects_to_maps

_ARRAYS = ("meta", "rgb", "mask", "scene_seed", "rects", "rect_scene", "rect_object")


def load_data_config(root: str | Path) -> DataConfig:
    """The config of the dataset in ``root``, from its checked manifest.

    Raises:
        ConfigError: ``root`` holds no ``manifest.json``.
        DataError: the manifest is truncated or corrupt.
    """
    return read_manifest(root).config


class GraspDataset(torch.utils.data.Dataset):
    """One split of a generated dataset.

    Args:
        root: The dataset folder (with ``manifest.json``).
        split: ``"train"``, ``"val"`` or ``"test"``.
        crop: ``(top, left, height, width)`` the maps cover, image pixels.
        map_scale: Map pixels per image pixel.
        limit: Keep only the first ``limit`` samples (None: all).
        completed_labels: Add to every object's rectangles those between neighbouring
            proposals of a part (:func:`~s2g_bench.data.label_completion.complete_labels`),
            for the metric and the training maps alike; the stored shards are unchanged.

    Raises:
        ConfigError: ``root`` holds no manifest, or ``split`` is not a split.
        DataError: the manifest or a shard of the split is truncated, corrupt or swapped
            (the message names the file).
    """

    def __init__(
        self,
        root: str | Path,
        split: str,
        crop: tuple[int, int, int, int] = (40, 0, 160, 224),
        map_scale: float = 0.5,
        limit: int | None = None,
        completed_labels: bool = False,
    ) -> None:
        if split not in SPLITS:
            raise ConfigError(f"split must be one of {SPLITS}, got {split!r}")
        self.root, self.split = Path(root), split
        # cast: tuple() of the (top, left, height, width) crop (a list from JSON too) keeps 4 ints
        self.crop, self.map_scale = cast(tuple[int, int, int, int], tuple(crop)), map_scale
        manifest = read_manifest(root)
        self.config = manifest.config
        rgb, masks, self.samples = [], [], []
        self.scene_seeds: list[int] = []
        self.object_rects: list[list[np.ndarray]] = []  # [scene][object] -> (K, 5)
        self.object_parts: list[list[list[str]]] = []
        self.scene_objects: list[list[str]] = []
        for sp, index, _ in shard_names(self.config):
            if sp != split:
                continue
            z = read_shard(manifest, f"{sp}-{index:04d}.npz", _ARRAYS)
            meta, base = z["meta"], len(self.scene_seeds)
            rgb.append(z["rgb"])
            masks.append(z["mask"])
            self.scene_seeds += z["scene_seed"].tolist()
            rects, rs, ro = z["rects"], z["rect_scene"], z["rect_object"]
            parts = np.asarray(meta["rect_parts"], dtype=object)
            for s, objects in enumerate(meta["scene_objects"]):
                self.scene_objects.append(objects)
                sel = [(rs == s) & (ro == k) for k in range(len(objects))]
                labels = [(rects[m], list(parts[m])) for m in sel]
                if completed_labels:
                    labels = [complete_labels(r, p) for r, p in labels]
                self.object_rects.append([r for r, _ in labels])
                self.object_parts.append([p for _, p in labels])
            for sample in meta["samples"]:
                self.samples.append({**sample, "scene": base + sample["scene"]})
        if limit is not None:
            self.samples = self.samples[:limit]
        self.rgb = np.concatenate(rgb) if rgb else np.zeros((0, 224, 224, 3), np.uint8)
        self.masks = np.concatenate(masks) if masks else np.zeros((0, 224, 224), np.int8)

    def __len__(self) -> int:
        return len(self.samples)

    def target_rects(self, i: int) -> np.ndarray:
        """(K, 5) every ground-truth rectangle of sample ``i``'s target (for the metric)."""
        s = self.samples[i]
        return self.object_rects[s["scene"]][s["object"]]

    def train_rects(self, i: int) -> np.ndarray:
        """(K, 5) the rectangles the maps are made from: the named part's, else all."""
        s = self.samples[i]
        rects = self.target_rects(i)
        if s["target_part"]:
            parts = np.asarray(self.object_parts[s["scene"]][s["object"]])
            rects = rects[parts == s["target_part"]]
        return rects

    def maps(self, i: int) -> np.ndarray:
        """(4, h, w) float32 training maps of sample ``i`` over the crop."""
        top, left, h, w = self.crop
        rects = self.train_rects(i).copy()
        rects[:, 0] -= left
        rects[:, 1] -= top
        size = (round(h * self.map_scale), round(w * self.map_scale))
        return rects_to_maps(rects, size, self.map_scale)

    def target_mask(self, i: int) -> np.ndarray:
        """(h, w) bool: sample ``i``'s target object's pixels over the crop, at map resolution."""
        s = self.samples[i]
        return self.object_mask(s["scene"], s["object"])

    def object_mask(self, scene: int, obj: int) -> np.ndarray:
        """(h, w) bool: object ``obj`` of ``scene``'s pixels over the crop, at map resolution."""
        top, left, h, w = self.crop
        mask = self.masks[scene, top : top + h, left : left + w] == obj
        size = (round(w * self.map_scale), round(h * self.map_scale))
        return cv2.resize(mask.astype(np.uint8), size, interpolation=cv2.INTER_NEAREST) > 0

    def image(self, scene: int) -> torch.Tensor:
        """(3, H, W) uint8 RGB of ``scene``."""
        return torch.from_numpy(self.rgb[scene]).permute(2, 0, 1)

    def __getitem__(self, i: int) -> dict[str, Any]:
        s = self.samples[i]
        return {
            "index": i,
            "scene": s["scene"],
            "scene_seed": self.scene_seeds[s["scene"]],
            "image": self.image(s["scene"]),
            "instruction": s["instruction"],
            "maps": torch.from_numpy(self.maps(i)),
            "target_mask": torch.from_numpy(self.target_mask(i)),
            "category_split": s["category_split"],
        }


def collate(items: list[dict[str, Any]]) -> dict[str, Any]:
    """Batches samples, keeping each scene's image once (``image_index`` maps back)."""
    scenes = list(dict.fromkeys(it["scene"] for it in items))
    where = {s: k for k, s in enumerate(scenes)}
    first = {it["scene"]: it["image"] for it in reversed(items)}
    seeds = {it["scene"]: it["scene_seed"] for it in items}
    return {
        "images": torch.stack([first[s] for s in scenes]),  # (S, 3, H, W) uint8 (or RGB-D)
        "scene_seeds": [seeds[s] for s in scenes],  # (S,) the images' scene seeds
        "image_index": torch.tensor([where[it["scene"]] for it in items]),  # (B,)
        "instructions": [it["instruction"] for it in items],
        "maps": torch.stack([it["maps"] for it in items]),  # (B, 4, h, w)
        "target_masks": torch.stack([it["target_mask"] for it in items]),  # (B, h, w) bool
        "index": torch.tensor([it["index"] for it in items]),
        "category_split": [it["category_split"] for it in items],
    }


def scene_batches(dataset: GraspDataset, batch_size: int, seed: int | None) -> Iterator[list[int]]:
    """Index batches of whole scenes, about ``batch_size`` samples each, shuffled by ``seed``
    (None keeps dataset order)."""
    by_scene: dict[int, list[int]] = {}
    for i, s in enumerate(dataset.samples):
        by_scene.setdefault(s["scene"], []).append(i)
    groups = list(by_scene.values())
    if seed is not None:
        order = np.random.default_rng(seed).permutation(len(groups))
        groups = [groups[k] for k in order]
    batch: list[int] = []
    for g in groups:
        if batch and len(batch) + len(g) > batch_size:
            yield batch
            batch = []
        batch += g
    if batch:
        yield batch


def make_loader(
    dataset: GraspDataset, batch_size: int = 32, seed: int | None = 0
) -> torch.utils.data.DataLoader:
    """A loader over :func:`scene_batches` (shuffled per ``seed``; None for evaluation).

    The loader draws its workers' base seed from a generator of its own, not from torch's
    global one, so iterating it leaves the global RNG where it was: a run resumed from a
    checkpoint stores the same torch RNG state as an uninterrupted one, whatever loaders its
    set-up iterated (the batches themselves come from ``seed`` alone)."""
    batches = list(scene_batches(dataset, batch_size, seed))
    return torch.utils.data.DataLoader(
        dataset, batch_sampler=batches, collate_fn=collate, generator=torch.Generator()
    )
