"""Commands that name a target by its super-category ("grasp the workshop tool") for training.

The seen names alone let the fusion learn 38 points of MiniLM's space; an unseen name falls
between them. A command naming the target's group (the ``group`` of ``categories.json``, which
spreads the split, so every group holds unseen categories too) teaches the fusion what a broader
word such as "tool" or "gadget" picks out, directions along which unseen names lie.
A group command is only made where the target is the one object of its group in the scene, so it
names exactly one object and keeps the sample's ground truth. ``household`` has no common noun
and gets none. No phrase holds a word of any category's name, display name or synonym (tested).
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np

from s2g_bench.sim.objects import category_info

GROUP_PHRASES: dict[str, tuple[str, ...]] = {
    "drinkware": ("drink container", "beverage vessel"),
    "cookware": ("cookware item", "stovetop cookware"),
    "utensils": ("eating utensil", "cutlery item"),
    "produce": ("produce item", "fresh produce"),
    "tools": ("workshop tool", "repair tool"),
    "electronics": ("electronic device", "gadget"),
    "office": ("office supply", "stationery item"),
}


def group_instruction(instruction: str, category: str, phrase: str) -> str | None:
    """``instruction`` with the target's spoken name replaced by ``phrase``, or None when the
    instruction holds none of ``category``'s spoken names (then no group command is made)."""
    for name in sorted(category_info(category).spoken_names, key=len, reverse=True):
        pattern = re.compile(rf"\b{re.escape(name)}\b", re.IGNORECASE)
        if pattern.search(instruction):
            return pattern.sub(phrase, instruction, count=1)
    return None


def group_instructions(
    samples: Sequence[dict], scene_objects: Sequence[Sequence[str]], seed: int
) -> list[str | None]:
    """One fixed group command per sample (None where none applies), the phrase drawn by
    ``seed``.

    Args:
        samples: :class:`~s2g_bench.data.dataset.GraspDataset` samples (``target``, ``scene``,
            ``instruction``).
        scene_objects: Each scene's object categories.
        seed: The run's seed (the draws come from ``(seed, 5)``).
    """
    rng = np.random.default_rng([seed, 5])
    picks = rng.random(len(samples))
    out: list[str | None] = []
    for s, pick in zip(samples, picks, strict=True):
        group = category_info(s["target"]).group
        phrases = GROUP_PHRASES.get(group)
        objects = scene_objects[s["scene"]]
        alone = sum(category_info(o).group == group for o in objects) == 1
        if not phrases or not alone:
            out.append(None)
            continue
        phrase = phrases[int(pick * len(phrases))]
        out.append(group_instruction(s["instruction"], s["target"], phrase))
    return out
