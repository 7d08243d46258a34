"""Instruction text for the envs, from the speech grammar's templates and the library's names.

Single targets use the grammar's ``part`` templates ("grasp the mug by its handle"); sequences
its ``sequence`` templates, extended to a third target with the template's own connector
("grasp the bear then the bottle then the cup").
"""

from __future__ import annotations

import numpy as np

from s2g_bench.errors import ConfigError
from s2g_bench.sim.objects import category_info
from s2g_bench.speech.commands import TEMPLATES


def _pick(items, rng: np.random.Generator) -> str:
    return str(items[int(rng.integers(len(items)))])


def _name(category: str, rng: np.random.Generator) -> str:
    return _pick(category_info(category).spoken_names, rng)


def _templates(phrasing: str, kind: str) -> tuple[str, ...]:
    if phrasing not in TEMPLATES:
        raise ConfigError(f"phrasing must be one of {sorted(TEMPLATES)}, got {phrasing!r}")
    return TEMPLATES[phrasing][kind]


def single_instruction(
    category: str, part: str, rng: np.random.Generator, phrasing: str = "train"
) -> str:
    """A command for one target and part, e.g. ``"grasp the mug by its handle"``."""
    template = _pick(_templates(phrasing, "part"), rng)
    return template.format(obj=_name(category, rng), part=part.replace("_", " "))


def sequence_instruction(
    categories: list[str], rng: np.random.Generator, phrasing: str = "train"
) -> str:
    """A command for 2-3 targets in order, e.g. ``"grasp the bear then the bottle"``."""
    if not 2 <= len(categories) <= 3:
        raise ConfigError(f"a sequence names 2 or 3 targets, got {len(categories)}")
    template = _pick(_templates(phrasing, "sequence"), rng)
    names = [_name(c, rng) for c in categories]
    text = template.format(obj=names[0], obj2=names[1])
    if len(names) == 3:
        start = template.index("{obj}") + len("{obj}")
        connector = template[start : template.index("{obj2}")]
        text += connector + names[2]
    return text
