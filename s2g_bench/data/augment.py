"""Training-time augmentation of scene-grouped batches.

Mirror images: left to right (``--hflip``) and, opt-in, top to bottom (``--vflip``; with both,
the four flips and half-turns of the crop, as GR-ConvNet-style pipelines rotate their images).
The commands name objects and parts, never sides, so a mirrored scene names the same grasps. A
top-to-bottom mirror also shows the table as if seen from the other side, which no camera of
the benchmark does: it is offered as an augmentation of the 2-D detector, not as a valid view
(it lowered the teacher's test H: benchmarks/TEACHER-EXPERIMENTS.md, "Tried: mirroring top to
bottom as well").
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


def affine_draws(
    rng: np.random.Generator, scenes: int, degrees: float, zoom: float, share: float = 0.5
) -> tuple[np.ndarray, np.ndarray]:
    """Random in-plane turns and zooms of a batch's scenes (``--affine``).

    Args:
        rng: The epoch's generator.
        scenes: Scenes in the batch.
        degrees: Largest turn, degrees either way (uniform).
        zoom: Largest zoom factor, >= 1; the factor is log-uniform in ``[1/zoom, zoom]``.
        share: Chance that a scene is transformed at all (the rest keep angle 0, zoom 1).

    Returns:
        (S,) turns in radians, counter-clockwise on screen, and (S,) zoom factors.
    """
    chosen = rng.random(scenes) < share
    angles = np.radians(rng.uniform(-degrees, degrees, scenes)) * chosen
    zooms = np.exp(rng.uniform(-np.log(zoom), np.log(zoom), scenes) * chosen)
    return angles, zooms


def _grid(angles: np.ndarray, zooms: np.ndarray, height: int, width: int) -> torch.Tensor:
    """(S, h, w, 2) ``grid_sample`` grid: where each output pixel of a turned and zoomed crop
    reads the original, about the crop's centre. Normalised coordinates squash the longer side,
    so the turn is built in pixels and rescaled (``height``, ``width``: the crop's aspect)."""
    c, s = np.cos(angles), np.sin(angles)
    theta = np.zeros((len(angles), 2, 3))
    # Output -> input: the inverse turn (on screen, v pointing down) and zoom, in pixels.
    theta[:, 0, 0], theta[:, 0, 1] = c / zooms, -s * height / width / zooms
    theta[:, 1, 0], theta[:, 1, 1] = s * width / height / zooms, c / zooms
    size = (len(angles), 1, height, width)
    return torch.nn.functional.affine_grid(
        torch.as_tensor(theta, dtype=torch.float32), size, align_corners=False
    )


def affine_images(
    images: torch.Tensor,
    angles: np.ndarray,
    zooms: np.ndarray,
    crop: tuple[int, int, int, int],
) -> torch.Tensor:
    """Turns and zooms each scene of ``images`` (S, C, H, W) inside ``crop`` (bilinear; the
    edge pixels fill what comes in from outside), a new tensor of the same dtype; the pixels
    outside the crop stay. Angles (S,) in radians, counter-clockwise on screen."""
    top, left, height, width = crop
    inside = images[..., top : top + height, left : left + width].float()
    grid = _grid(angles, zooms, height, width)
    moved = torch.nn.functional.grid_sample(
        inside, grid, mode="bilinear", padding_mode="border", align_corners=False
    )
    if images.dtype == torch.uint8:
        moved = moved.round().clamp(0, 255)
    images = images.clone()
    images[..., top : top + height, left : left + width] = moved.to(images.dtype)
    return images


def affine_masks(
    masks: torch.Tensor, image_index: torch.Tensor, angles: np.ndarray, zooms: np.ndarray
) -> torch.Tensor:
    """Per-sample maps or masks (B, ..., h, w) over the crop, moved with their scenes (nearest
    pixel, zeros from outside; ``image_index`` (B,) gives each row's scene), same dtype."""
    shape = masks.shape
    flat = masks.reshape(shape[0], -1, *shape[-2:]).float()
    rows = image_index.numpy()
    grid = _grid(angles[rows], zooms[rows], shape[-2], shape[-1])
    moved = torch.nn.functional.grid_sample(
        flat, grid, mode="nearest", padding_mode="zeros", align_corners=False
    )
    return moved.reshape(shape).to(masks.dtype)


def affine_grasp_maps(
    maps: torch.Tensor, image_index: torch.Tensor, angles: np.ndarray, zooms: np.ndarray
) -> torch.Tensor:
    """Grasp maps (B, 4, h, w) over the crop as the turned and zoomed scenes would have them: the
    pixels moved (:func:`affine_masks`), a grasp's angle turned with the scene (2theta by twice
    the turn) and its opening scaled by the zoom (the width map is clipped to 1, as built)."""
    maps = affine_masks(maps, image_index, angles, zooms)
    rows = image_index.numpy()
    c2 = torch.as_tensor(np.cos(2 * angles[rows]), dtype=maps.dtype)[:, None, None]
    s2 = torch.as_tensor(np.sin(2 * angles[rows]), dtype=maps.dtype)[:, None, None]
    cos, sin = maps[:, 1].clone(), maps[:, 2].clone()
    maps[:, 1] = cos * c2 - sin * s2
    maps[:, 2] = sin * c2 + cos * s2
    zoom = torch.as_tensor(zooms[rows], dtype=maps.dtype)[:, None, None]
    maps[:, 3] = (maps[:, 3] * zoom).clamp(max=1.0)
    return maps
