"""The DWT front end: one-level Haar subbands LL, LH, HL of each channel, HH discarded.

:func:`haar_subbands` is PyWavelets' ``pywt.dwt2(x, "haar")`` (periodization-free, even
sizes) computed as a fixed stride-2 convolution, so it runs batched inside the network; the
tests check it against PyWavelets to float precision. Subband names follow the paper (and
PyWavelets' ``cA, cH, cV, cD``): LL coarse, LH horizontal detail, HL vertical, HH diagonal.

:func:`stem_from_rgb` turns the teacher's first convolution (3x3, stride 2, on RGB) into a
3x3, stride-1 convolution on the 9 half-resolution subbands that computes exactly the same
features whenever HH is zero: the Haar transform is orthonormal, so every 2x2 block of pixels
is a fixed combination of its four coefficients. The student starts from the teacher's
behaviour minus the HH content and adapts its first layers from there.
"""

from __future__ import annotations

import torch
from torch.nn import functional as F

# Haar analysis kernels over a 2x2 block [[a, b], [c, d]] (rows, columns), orthonormal.
_HAAR = torch.tensor(
    [
        [[0.5, 0.5], [0.5, 0.5]],  # LL  (cA)
        [[0.5, 0.5], [-0.5, -0.5]],  # LH  (cH, horizontal detail)
        [[0.5, -0.5], [0.5, -0.5]],  # HL  (cV, vertical detail)
        [[0.5, -0.5], [-0.5, 0.5]],  # HH  (cD, diagonal detail)
    ]
)
KEPT = ("LL", "LH", "HL")


def haar_subbands(x: torch.Tensor, keep: tuple[str, ...] = KEPT) -> torch.Tensor:
    """One-level Haar DWT of each channel.

    Args:
        x: (B, C, H, W) with H and W even.
        keep: the subbands to return, in order, from ``("LL", "LH", "HL", "HH")``.

    Returns:
        (B, len(keep) * C, H/2, W/2): subband-major (all channels' LL first, then LH, ...).
    """
    b, c, h, w = x.shape
    if h % 2 or w % 2:
        raise ValueError(f"DWT needs even height and width, got {h}x{w}")
    names = ("LL", "LH", "HL", "HH")
    kernels = torch.stack([_HAAR[names.index(k)] for k in keep]).to(x)  # (S, 2, 2)
    out = F.conv2d(x.reshape(b * c, 1, h, w), kernels[:, None], stride=2)  # (B*C, S, h, w)
    return (
        out.reshape(b, c, len(keep), h // 2, w // 2).transpose(1, 2).reshape(b, -1, h // 2, w // 2)
    )


def stem_from_rgb(weight: torch.Tensor, keep: tuple[str, ...] = KEPT) -> torch.Tensor:
    """The subband-domain kernel equal to a 3x3 stride-2 RGB kernel on HH-free images.

    Args:
        weight: (O, C, 3, 3) kernel of a stride-2, padding-1 convolution.
        keep: the subbands the new convolution reads (as :func:`haar_subbands`).

    Returns:
        (O, len(keep) * C, 3, 3) kernel of a stride-1, padding-1 convolution over the
        half-resolution subbands.
    """
    o, c, kh, kw = weight.shape
    if (kh, kw) != (3, 3):
        raise ValueError(f"expected a 3x3 kernel, got {kh}x{kw}")
    # Kernel tap u of the stride-2 conv at output i reads pixel 2i + u - 1: block i - 1 (its
    # second row) for u = 0, block i for u = 1, 2. As (block tap, row in block):
    where = {0: (0, 1), 1: (1, 0), 2: (1, 1)}
    names = ("LL", "LH", "HL", "HH")
    out = weight.new_zeros(o, len(keep), c, 3, 3)
    for s, name in enumerate(keep):
        basis = _HAAR[names.index(name)].to(weight)
        for u in range(3):
            a, p = where[u]
            for v in range(3):
                b, q = where[v]
                out[:, s, :, a, b] += weight[:, :, u, v] * basis[p, q]
    return out.reshape(o, len(keep) * c, 3, 3)
