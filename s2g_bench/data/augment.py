"""Training-time augmentation of scene-grouped batches.

Mirror images: left to right (``--hflip``) and, opt-in, top to bottom (``--vflip``; with both,
the four flips and half-turns of the crop, as GR-ConvNet-style pipelines rotate their images).
The commands name objects and parts, never sides, so a mirrored scene names the same grasps. A
top-to-bottom mirror also shows the table as if seen from the other side, which no camera of
the benchmark does: it is offered as an augmentation of the 2-D detector, not as a valid view
(it lowered the teacher's test H: README, "Tried: mirroring top to bottom as well").
Colour is left alone (it tells categories apart).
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
    *,
    vertical: bool = False,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Mirrors the chosen scenes of a batch left to right, inside the crop the network sees.

    Args:
        images: (S, C, H, W) the batch's scene images (RGB, or RGB-D).
        maps: (B, 4, h, w) training maps over the crop (quality, cos 2theta, sin 2theta,
            width), each of the scene ``image_index[b]``.
        image_index: (B,) long, the scene of each sample.
        flip: (S,) bool, which scenes to mirror.
        crop: ``(top, left, height, width)`` of the image the maps cover, pixels.
        vertical: Mirror top to bottom instead.

    Returns:
        New (images, maps). A mirrored rectangle's angle theta becomes -theta (either way):
        cos 2theta stays, sin 2theta changes sign; quality and width only move.
    """
    if not np.asarray(flip, bool).any():
        return images, maps
    return (
        mirror_images(images, flip, crop, vertical=vertical),
        mirror_grasp_maps(maps, image_index, flip, vertical=vertical),
    )


def mirror_images(
    images: torch.Tensor,
    flip: np.ndarray,
    crop: tuple[int, int, int, int],
    *,
    vertical: bool = False,
) -> torch.Tensor:
    """Mirrors the scenes ``flip`` (S,) chooses of ``images`` (S, C, H, W) left to right inside
    ``crop``'s columns (``vertical``: top to bottom inside its rows), a new tensor (the pixels
    outside the crop stay)."""
    flip_t = torch.as_tensor(np.asarray(flip, bool))
    top, left, height, width = crop
    images = images.clone()
    if vertical:
        inside = images[flip_t, :, top : top + height]
        images[flip_t, :, top : top + height] = inside.flip(-2)
    else:
        inside = images[flip_t, ..., left : left + width]
        images[flip_t, ..., left : left + width] = inside.flip(-1)
    return images


def mirror_grasp_maps(
    maps: torch.Tensor, image_index: torch.Tensor, flip: np.ndarray, *, vertical: bool = False
) -> torch.Tensor:
    """Grasp maps (B, 4, h, w) over the crop as the mirrored scenes ``flip`` (S,) would have
    them, a new tensor: mirrored (``vertical``: top to bottom), sin 2theta negated
    (``image_index`` (B,) gives each row's scene). Its own inverse."""
    maps = mirror_masks(maps, image_index, flip, vertical=vertical)
    rows = torch.as_tensor(np.asarray(flip, bool))[image_index]
    maps[rows, 2] = -maps[rows, 2]
    return maps


def mirror_masks(
    masks: torch.Tensor, image_index: torch.Tensor, flip: np.ndarray, *, vertical: bool = False
) -> torch.Tensor:
    """Mirrors per-sample maps or masks (B, ..., h, w) over the crop, a new tensor, the rows of
    the scenes ``flip`` (S,) chooses (``image_index`` (B,) gives each row's scene);
    ``vertical``: top to bottom."""
    rows = torch.as_tensor(np.asarray(flip, bool))[image_index]
    masks = masks.clone()
    masks[rows] = masks[rows].flip(-2 if vertical else -1)
    return masks
