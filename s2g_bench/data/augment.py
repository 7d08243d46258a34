"""Training-time augmentation of scene-grouped batches.

Only the mirror image left to right: the commands name objects and parts, never sides, so a
mirrored scene is as valid as the one rendered. Colour is left alone (it tells categories
apart), and so is the geometry along the camera's depth (the view looks down at the table).
"""

from __future__ import annotations

import numpy as np
import torch


def hflip_batch(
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
    return hflip_images(images, flip, crop), hflip_grasp_maps(maps, image_index, flip)


def hflip_images(
    images: torch.Tensor, flip: np.ndarray, crop: tuple[int, int, int, int]
) -> torch.Tensor:
    """Mirrors the scenes ``flip`` (S,) chooses of ``images`` (S, 3, H, W) left to right inside
    ``crop``'s columns, a new tensor (the pixels outside the crop stay)."""
    flip_t = torch.as_tensor(np.asarray(flip, bool))
    _, left, _, width = crop
    images = images.clone()
    inside = images[flip_t, ..., left : left + width]
    images[flip_t, ..., left : left + width] = inside.flip(-1)
    return images


def hflip_grasp_maps(
    maps: torch.Tensor, image_index: torch.Tensor, flip: np.ndarray
) -> torch.Tensor:
    """Grasp maps (B, 4, h, w) over the crop as the mirrored scenes ``flip`` (S,) would have
    them, a new tensor: mirrored, sin 2theta negated (``image_index`` (B,) gives each row's
    scene). Its own inverse."""
    maps = hflip_masks(maps, image_index, flip)
    rows = torch.as_tensor(np.asarray(flip, bool))[image_index]
    maps[rows, 2] = -maps[rows, 2]
    return maps


def hflip_masks(masks: torch.Tensor, image_index: torch.Tensor, flip: np.ndarray) -> torch.Tensor:
    """Mirrors per-sample maps or masks (B, ..., w) over the crop, a new tensor, the rows of the
    scenes ``flip`` (S,) chooses (``image_index`` (B,) gives each row's scene)."""
    rows = torch.as_tensor(np.asarray(flip, bool))[image_index]
    masks = masks.clone()
    masks[rows] = masks[rows].flip(-1)
    return masks
