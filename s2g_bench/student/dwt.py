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

:func:`denoised_subbands` adds wavelet shrinkage (Donoho and Johnstone's soft thresholding), a
deviation from the paper, which only discards HH: with this project's detector, trained from
scratch on clean renders, dropping HH alone barely helps under the paper's Poisson-Gaussian
noise (the shipped student's plain subbands: test H 0.045 against the teacher's 0.039 at the
severe level). The discarded HH gives the noise level, sigma = median(|HH|) / 0.6745 per image
and channel; LH and HL are soft-thresholded at ``threshold * sigma`` and LL is denoised the
same way through ``ll_levels`` further Haar levels. Nothing is learned and nothing is trained
on noise: on a clean render more than half of HH is exactly zero, so sigma is 0 and the
subbands pass unchanged (bit for bit), which keeps training on clean images identical with or
without it.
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


def haar_inverse(subbands: torch.Tensor) -> torch.Tensor:
    """Inverse of :func:`haar_subbands` with all four subbands, (B, 4C, h, w) -> (B, C, 2h, 2w)."""
    b, s, h, w = subbands.shape
    if s % 4:
        raise ValueError(f"expected the four subbands of each channel, got {s} maps")
    c = s // 4
    x = subbands.reshape(b, 4, c, h, w).transpose(1, 2).reshape(b * c, 4, h, w)
    # Orthonormal: the synthesis kernels are the analysis kernels.
    return F.conv_transpose2d(x, _HAAR.to(x)[:, None], stride=2).reshape(b, c, 2 * h, 2 * w)


def soft_threshold(x: torch.Tensor, tau: torch.Tensor) -> torch.Tensor:
    """sign(x) * max(|x| - tau, 0), ``tau`` broadcast against ``x``."""
    return torch.sign(x) * F.relu(x.abs() - tau)


def noise_sigma(hh: torch.Tensor) -> torch.Tensor:
    """(B, C, 1, 1) robust noise level of each channel from its HH subband (B, C, h, w)."""
    return hh.abs().flatten(2).median(-1).values[..., None, None] / 0.6745


def _denoise(x: torch.Tensor, tau: torch.Tensor, levels: int) -> torch.Tensor:
    if levels == 0:
        return x
    c = x.shape[1]
    ll, details = haar_subbands(x, ("LL", "LH", "HL", "HH")).split([c, 3 * c], dim=1)
    details = soft_threshold(details, tau.repeat(1, 3, 1, 1))
    return haar_inverse(torch.cat([_denoise(ll, tau, levels - 1), details], 1))


def denoised_subbands(x: torch.Tensor, threshold: float = 3.0, ll_levels: int = 2) -> torch.Tensor:
    """LL, LH, HL of each channel (as :func:`haar_subbands`) after wavelet shrinkage.

    Args:
        x: (B, C, H, W), H and W divisible by ``2 ** (ll_levels + 1)``.
        threshold: soft threshold in units of the HH noise level; 0 turns shrinkage off.
        ll_levels: further Haar levels through which LL is denoised.

    Returns:
        (B, 3C, H/2, W/2), exactly :func:`haar_subbands` ``(x)`` where the noise level is 0.
    """
    b, c, h, w = x.shape
    ll, lh, hl, hh = haar_subbands(x, ("LL", "LH", "HL", "HH")).split(c, dim=1)
    plain = torch.cat([ll, lh, hl], 1)
    if threshold <= 0:
        return plain
    step = 2 ** (ll_levels + 1)
    if h % step or w % step:
        raise ValueError(f"{ll_levels} LL levels need sizes divisible by {step}, got {h}x{w}")
    sigma = noise_sigma(hh)
    tau = threshold * sigma
    shrunk = torch.cat(
        [_denoise(ll, tau, ll_levels), soft_threshold(lh, tau), soft_threshold(hl, tau)], 1
    )
    return torch.where(sigma.repeat(1, 3, 1, 1) > 0, shrunk, plain)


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
