"""Poisson-Gaussian camera noise, as in the paper's robustness tables, in two readings.

For an image ``x`` scaled to [0, 1]: ``y = Poisson(lam * x) / lam + N(0, sigma^2)``, clipped to
[0, 1] and quantised back to uint8. Smaller ``lam`` means fewer photons, so more shot noise;
the standard deviation at intensity ``x`` is ``sqrt(x / lam + sigma^2)`` (:meth:`CameraNoise.std`).

The paper gives "mild" as lambda 30, sigma 0.01 and "severe" as lambda 10, sigma 0.02 (the
PoGaIN model it cites), without the intensity scale. Two readings, both presets:

=================  ===============  =================================  ==================
preset             lam (in [0, 1])  reading                            std at mid-grey
=================  ===============  =================================  ==================
``mild``           30               lambda photons at full intensity   0.129 (33 levels)
``severe``         10               (intensities in [0, 1], PoGaIN's)  0.224 (57 levels)
``mild-255``       30 x 255 = 7650  lambda photons per grey level      0.0129 (3.3 levels)
``severe-255``     10 x 255 = 2550  (intensities in 0-255, the draw    0.0244 (6.2 levels)
                                    ``Poisson(lam * X) / lam`` on the
                                    uint8 image), sigma in [0, 1]
=================  ===============  =================================  ==================

(mid-grey x = 0.5, e.g. ``sqrt(0.5 / 30 + 0.01^2) = 0.129``; in grey levels, times 255.) The
first reading, the default one, is heavy: the text teacher keeps about a sixth of its clean H
under ``mild``, where the paper's teacher keeps 91%. The 0-255 reading is the one that the
paper's table implies (``docs/results.md#camera-noise-readings`` measures both); the suites
name both (``tasks/paper.toml``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from s2g_bench.errors import ConfigError

if TYPE_CHECKING:
    import torch


@dataclass(frozen=True)
class CameraNoise:
    """Poisson-Gaussian noise parameters.

    Attributes:
        lam: Photon count at full intensity (Poisson rate), > 0.
        sigma: Standard deviation of the additive Gaussian read noise, in [0, 1] image units.
    """

    lam: float
    sigma: float

    def __post_init__(self) -> None:
        if not np.isfinite(self.lam) or self.lam <= 0:
            raise ConfigError(f"camera noise lam must be a positive number, got {self.lam!r}")
        if not np.isfinite(self.sigma) or not 0 <= self.sigma <= 1:
            raise ConfigError(f"camera noise sigma must be in [0, 1], got {self.sigma!r}")

    def std(self, x: float) -> float:
        """Standard deviation of the noise at intensity ``x`` in [0, 1], before clipping and
        quantisation, in [0, 1] units: ``sqrt(x / lam + sigma^2)``."""
        return float(np.sqrt(x / self.lam + self.sigma**2))

    def apply(self, rgb: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Returns a noisy copy of a (H, W, 3) uint8 image."""
        x = rgb.astype(np.float64) / 255.0
        y = rng.poisson(self.lam * x) / self.lam + rng.normal(0.0, self.sigma, x.shape)
        return np.clip(np.rint(y * 255.0), 0, 255).astype(np.uint8)


GREY_LEVELS = 255.0  # the 0-255 reading: lambda counts photons per grey level


def per_grey_level(lam: float, sigma: float) -> CameraNoise:
    """The paper's ``lambda`` read as photons per grey level of a 0-255 image (sigma stays in
    [0, 1] units): ``Poisson(lam * X) / lam`` on ``X = 255 x`` is this class's draw with
    ``lam * 255``."""
    return CameraNoise(lam=lam * GREY_LEVELS, sigma=sigma)


NOISE_PRESETS: dict[str, CameraNoise | None] = {
    "none": None,
    "mild": CameraNoise(lam=30.0, sigma=0.01),
    "severe": CameraNoise(lam=10.0, sigma=0.02),
    "mild-255": per_grey_level(30.0, 0.01),
    "severe-255": per_grey_level(10.0, 0.02),
}


def resolve_camera_noise(spec: str | dict | CameraNoise | None) -> CameraNoise | None:
    """Turns a preset name, ``{"lam": .., "sigma": ..}`` or None into a :class:`CameraNoise`."""
    if spec is None or isinstance(spec, CameraNoise):
        return spec
    if isinstance(spec, str):
        if spec not in NOISE_PRESETS:
            raise ConfigError(
                f"unknown camera noise preset {spec!r}; expected one of {sorted(NOISE_PRESETS)} "
                "or a dict with 'lam' and 'sigma'"
            )
        return NOISE_PRESETS[spec]
    if isinstance(spec, dict):
        if set(spec) != {"lam", "sigma"}:
            raise ConfigError(f"camera noise dict needs exactly 'lam' and 'sigma', got {spec}")
        return CameraNoise(lam=float(spec["lam"]), sigma=float(spec["sigma"]))
    raise ConfigError(f"camera noise must be a preset name, a dict or None, got {spec!r}")


def noise_rng(scene_seed: int, rerun: int = 0) -> np.random.Generator:
    """The generator of a scene's camera noise in re-run ``rerun``: one draw per (scene, re-run),
    shared by the benchmark, ``eval-teacher`` and ``eval-student``, so all see the same pixels."""
    return np.random.default_rng([int(scene_seed), int(rerun), 0x5EED])


def noisy_images(
    images: torch.Tensor,
    spec: str | dict | CameraNoise | None,
    seeds: Sequence[int],
    rerun: int = 0,
) -> torch.Tensor:
    """Seeded camera noise on a batch of dataset images, for detection benchmarks.

    Args:
        images: (S, 3, H, W) uint8.
        spec: a preset name (``"none"``, ``"mild"``, ``"severe"``, ``"mild-255"``,
            ``"severe-255"``), parameters, or None.
        seeds: (S,) each image's scene seed; image ``k``'s noise is drawn from
            (seeds[k], rerun) alone, so every policy sees the same noisy pixels.
        rerun: the re-run index.

    Returns:
        (S, 3, H, W) uint8, the input itself when there is no noise.
    """
    import torch

    noise = resolve_camera_noise(spec)
    if noise is None:
        return images
    if images.ndim != 4 or images.shape[1] != 3 or images.dtype != torch.uint8:
        raise ConfigError(
            f"camera noise applies to (S, 3, H, W) uint8 RGB, got {tuple(images.shape)} "
            f"{images.dtype} (RGB-D inputs have no noise model)"
        )
    out = []
    for img, seed in zip(images.permute(0, 2, 3, 1).numpy(), seeds, strict=True):
        out.append(torch.from_numpy(noise.apply(img, noise_rng(seed, rerun))))
    return torch.stack(out).permute(0, 3, 1, 2).contiguous()
