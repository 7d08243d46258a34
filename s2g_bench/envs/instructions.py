"""Instruction text for the envs, phrased from the object library's names."""

from __future__ import annotations

import numpy as np

from s2g_bench.sim.objects import category_info


def _name(category: str, rng: np.random.Generator) -> str:
    names = category_info(category).spoken_names
    return str(names[int(rng.integers(len(names)))])


def single_instruction(category: str, part: str, rng: np.random.Generator) -> str:
    """A command for one target and part, e.g. ``"grasp the mug by its handle"``."""
    return f"grasp the {_name(category, rng)} by its {part.replace('_', ' ')}"


def sequence_instruction(categories: list[str], rng: np.random.Generator) -> str:
    """A command for targets in order, e.g. ``"grasp the bear then the bottle"``."""
    names = [_name(c, rng) for c in categories]
    return "grasp the " + " then the ".join(names)
