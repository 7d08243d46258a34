"""The batched detector pass that the teacher-based and student policies share.

:func:`detect_batch` runs a :class:`~s2g_bench.models.teacher.Teacher` (or a student, which is
one) on many (image, command) pairs at once: each distinct image is encoded once (the items of
one scene, and conditions that differ only in the voice, share it), with the fusion's keys and
values of its tokens (:meth:`~s2g_bench.models.teacher.Teacher.image_memory`), in chunks of
exactly ``IMAGE_CHUNK`` images; then the [CLS] and the decoder run in chunks of exactly
``size`` pairs, each distinct (image, command) pair once (a text policy's input is the same
under conditions that differ only in the voice or the room). A short chunk is filled by repeating its last entry, so every network call has the same
batch size whatever the inputs: the floats of one pair do not depend on the pairs beside it
(batch-size-dependent kernels would otherwise shift them by ~1e-6), and an item scores the same
in any batch, unit or worker. The rectangles are decoded as ``act`` decodes them.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Hashable, Sequence

import numpy as np
import torch

from s2g_bench.grasp.maps import maps_to_image_rects

IMAGE_CHUNK = 4  # images the encoder sees a call on the batched path
TokensFn = Callable[[list[int]], tuple[torch.Tensor, torch.Tensor]]
Memory = list[tuple[torch.Tensor, torch.Tensor]]


def digest(array: np.ndarray) -> str:
    """A content key of an array (shape, dtype and bytes)."""
    h = hashlib.blake2b(digest_size=16)
    h.update(f"{array.shape}{array.dtype}".encode())
    h.update(np.ascontiguousarray(array).tobytes())
    return h.hexdigest()


def filled_chunks(n: int, size: int) -> list[tuple[list[int], int]]:
    """``range(n)`` in chunks of exactly ``size`` indices, the last filled by repeating its
    last index: ``[(indices, real), ...]`` with ``real`` the chunk's own count."""
    out = []
    for start in range(0, n, size):
        real = list(range(start, min(n, start + size)))
        out.append((real + [real[-1]] * (size - len(real)), len(real)))
    return out


def _cat(parts: list[list[torch.Tensor]]) -> list[torch.Tensor]:
    return [torch.cat(level) for level in zip(*parts, strict=True)]


def _encode_unique(model, images: Sequence[np.ndarray]) -> tuple[list, Memory, list[int]]:
    """Encoder features and fusion memory of each distinct image (in chunks of
    ``IMAGE_CHUNK``) and, per input, the row of its image."""
    first: dict[str, int] = {}
    index = [first.setdefault(digest(im), len(first)) for im in images]
    unique = [images[index.index(u)] for u in range(len(first))]
    # (U, 3, 224, 224) uint8 with the channels-last strides the single path's image has
    stacked = torch.from_numpy(np.stack(unique)).permute(0, 3, 1, 2)
    feats, keys, values = [], [], []
    for rows, real in filled_chunks(len(unique), IMAGE_CHUNK):
        f = model.encode_image(stacked[rows])
        memory = model.image_memory(f)
        feats.append([x[:real] for x in f])
        keys.append([k[:real] for k, _ in memory])
        values.append([v[:real] for _, v in memory])
    return _cat(feats), list(zip(_cat(keys), _cat(values), strict=True)), index


@torch.no_grad()
def detect_batch(
    model,
    images: Sequence[np.ndarray],
    tokens_fn: TokensFn,
    size: int,
    commands: Sequence[Hashable] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Maps and top-1 rectangles of ``len(images)`` (image, command) pairs.

    Args:
        model: The teacher or student, in eval mode, on any device.
        images: One (224, 224, 3) uint8 image per pair (checked by the caller).
        tokens_fn: ``tokens_fn(pairs)``: the fusion's input tokens (size, T, 384) and mask
            (size, T) of the listed pairs (indices into the inputs, a filled chunk).
        size: Pairs a [CLS] and decoder call.
        commands: A key of each pair's command (its text, its waveform's digest); pairs with
            the same image and key are computed once. None: every pair is its own.

    Returns:
        (N, 4, h, w) float32 maps over the crop and (N, 5) rectangles in image pixels.
    """
    feats_u, memory_u, index = _encode_unique(model, images)
    keys = [(index[p], p if commands is None else commands[p]) for p in range(len(images))]
    first: dict[tuple[int, Hashable], int] = {}
    same = [first.setdefault(key, len(first)) for key in keys]  # each pair's distinct pair
    distinct: list[int] = []  # the first pair of each distinct pair
    for p, u in enumerate(same):
        if u == len(distinct):
            distinct.append(p)
    maps = []
    for chunk, real in filled_chunks(len(distinct), size):
        pairs = [distinct[c] for c in chunk]
        rows = torch.tensor([index[p] for p in pairs], device=feats_u[0].device)
        feats = [f[rows] for f in feats_u]
        tokens, mask = tokens_fn(pairs)
        cls = model.cls_from_memory(tokens, mask, [(k[rows], v[rows]) for k, v in memory_u])
        maps.append(model.decode(feats, cls)[:real].cpu().numpy())
    out = np.concatenate(maps)
    rects = maps_to_image_rects(out, model.cfg)
    return out[same], rects[same]
