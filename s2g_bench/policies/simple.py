"""The two reference policies without a model: the ground-truth oracle and random.

``gt-oracle`` returns a ground-truth rectangle of the current target
(:func:`s2g_bench.envs.oracle.oracle_action`), so in execution it measures the world itself
and in detection it scores 1 by construction. ``random`` returns a rectangle drawn uniformly
inside the image from the input's seed, the floor any policy must beat. Card keys of
``random``: ``width_range`` (opening in pixels at 224 wide, default [8, 48]) and
``height_ratio`` (jaw height over opening, default 0.5).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from s2g_bench.envs.oracle import oracle_action
from s2g_bench.errors import ConfigError
from s2g_bench.policies.base import GraspPolicy, PolicyInput, PolicyOutput, elapsed_ms


class GtOraclePolicy(GraspPolicy):
    """A ground-truth rectangle of the current target, preferring the commanded part."""

    def __init__(self, name: str, card: dict[str, Any]) -> None:
        super().__init__(name, "oracle", card)

    def act(self, inp: PolicyInput) -> PolicyOutput:
        start = time.perf_counter()
        info = {
            "target_grasps": inp.gt_rects,
            "target_grasp_parts": inp.gt_parts,
            "target_part": inp.target_part,
        }
        rect = oracle_action(info)
        return PolicyOutput(rect, grasp_ms=elapsed_ms(start))


class RandomPolicy(GraspPolicy):
    """A uniformly random rectangle inside the image, seeded by the input's seed.

    Args:
        name: Registry name.
        card: The card (see the module docstring for its keys).
    """

    def __init__(self, name: str, card: dict[str, Any]) -> None:
        super().__init__(name, "none", card)
        lo, hi = (float(x) for x in card.get("width_range", (8.0, 48.0)))
        if not 0 < lo <= hi:
            raise ConfigError(f"random: width_range must satisfy 0 < lo <= hi, got {lo, hi}")
        self.width_range = (lo, hi)
        self.height_ratio = float(card.get("height_ratio", 0.5))

    def act(self, inp: PolicyInput) -> PolicyOutput:
        start = time.perf_counter()
        h, w = inp.image.shape[:2]
        rng = np.random.default_rng(inp.seed)
        scale = w / 224.0  # the card's widths are for a 224-wide image
        width = rng.uniform(*self.width_range) * scale
        rect = np.array(
            [
                rng.uniform(0, w - 1),
                rng.uniform(0, h - 1),
                rng.uniform(-np.pi / 2, np.pi / 2),
                width,
                width * self.height_ratio,
            ],
            np.float32,
        )
        return PolicyOutput(rect, grasp_ms=elapsed_ms(start))


def load(name: str, folder: Path, card: dict[str, Any]) -> GraspPolicy:
    """The loader for ``gt-oracle`` and ``random`` (by the card's ``kind``)."""
    kind = card.get("kind")
    if kind == "gt-oracle":
        return GtOraclePolicy(name, card)
    if kind == "random":
        return RandomPolicy(name, card)
    raise ConfigError(f"{folder}/card.json: kind must be 'gt-oracle' or 'random', got {kind!r}")
