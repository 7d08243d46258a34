"""Training-time augmentation of scene-grouped batches: mirroring left to right (the shipped
recipes' ``hflip``).

The commands name objects and parts, never sides, so a mirrored scene names the same grasps.
Colour is left alone (it tells categories apart). Other augmentations that were tried (top to
bottom mirrors, turns and zooms): ``docs/experiments/teacher.md``.
"""

from __future__ import annotations

import numpy as np
import torch


def mirror_batch(
    images: torch.Tensor,
    maps: torch.Tensor,
    image_index: torch.Tensor,
    flip: np.ndarray,
    crop: tuple[int, int, int, int],
) -> tuple[torch.Tensor, torch.Tensor]:
    """Mirrors the chosen scenes of a batch left to right, inside the crop the network sees.

    Args:
        images: (S, 3, H, W) the batch's scene images.
        maps: (B, 4, h, w) training maps over the crop (quality, cos 2theta, sin 2theta,
            width), each of the scene ``image_index[b]``.
        image_index: (B,) long, the scene of each sample.
        flip: (S,) bool, which scenes to mirror.
        crop: ``(top, left, height, width)`` of the image the maps cover, pixels.

    Returns:
        New (images, maps). A mirrored rectangle's angle theta becomes -theta: cos 2theta
        stays, sin 2theta changes sign; quality and width only move.
    """
    if not np.asarray(flip, bool).any():
        return images, maps
    return mirror_images(images, flip, crop), mirror_grasp_maps(maps, image_index, flip)


def mirror_images(
    images: torch.Tensor, flip: np.ndarray, crop: tuple[int, int, int, int]
) -> torch.Tensor:
    """Mirrors the scenes ``flip`` (S,) chooses of ``images`` (S, C, H, W) left to right inside
    ``crop``'s columns, a new tensor (the pixels outside the crop stay)."""
    flip_t = torch.as_tensor(np.asarray(flip, bool))
    _, left, _, width = crop
    images = images.clone()
    inside = images[flip_t, ..., left : left + width]
    images[flip_t, ..., left : left + width] = inside.flip(-1)
    return images


def mirror_grasp_maps(
    maps: torch.Tensor, image_index: torch.Tensor, flip: np.ndarray
) -> torch.Tensor:
    """Grasp maps (B, 4, h, w) over the crop as the mirrored scenes ``flip`` (S,) would have
    them, a new tensor: mirrored, sin 2theta negated (``image_index`` (B,) gives each row's
    scene). Its own inverse."""
    maps = mirror_masks(maps, image_index, flip)
    rows = torch.as_tensor(np.asarray(flip, bool))[image_index]
    maps[rows, 2] = -maps[rows, 2]
    return maps


def mirror_masks(masks: torch.Tensor, image_index: torch.Tensor, flip: np.ndarray) -> torch.Tensor:
    """Mirrors per-sample maps or masks (B, ..., h, w) over the crop left to right, a new
    tensor, the rows of the scenes ``flip`` (S,) chooses (``image_index`` (B,) gives each
    row's scene)."""
    rows = torch.as_tensor(np.asarray(flip, bool))[image_index]
    masks = masks.clone()
    masks[rows] = masks[rows].flip(-1)
    return masks
