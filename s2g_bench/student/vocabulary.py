"""KD-only commands over the benchmark's own vocabulary, beyond the grasp data's seen categories.

The grasp data name only the seen categories, so a projector trained on them alone never
hears any other object name and maps unseen names poorly, while the text teacher's MiniLM and
the Whisper cascade's decoder both know every English name from their pretraining. The KD loss
needs no grasp label: the teacher's [CLS] of any (image, text) pair is a target. These commands
("pick up the kettle", "grasp the headphones by the ear cup") are drawn as the benchmark's
commands are: a category (seen or unseen) uniformly, one of its phrases, and for half the
commands one of its own grasp parts, so the unseen categories' parts ("ear cup", "lip") are
heard as words too. With 16 of the 54 categories unseen, about 30% of these commands name an
unseen one. The training images are the train split's, which hold seen categories only, so no
unseen object's image or grasp label reaches training: only words, as the baselines' language
models learnt them in pretraining (the pocketsphinx cascade's grammar lists them too).

Command ``i`` is drawn from ``stable_seed("categories", seed, i)`` alone, so the first N of a
longer list are the N of a shorter one (the data-size ablation takes prefixes). Other
vocabularies that were tried (an LVIS-like list of other objects): ``docs/experiments/students.md``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from s2g_bench.seeding import stable_seed
from s2g_bench.sim.catalog import Category, load_categories
from s2g_bench.speech.commands import TEMPLATES, spoken


def _object_command(rng: np.random.Generator, name: str) -> str:
    group = TEMPLATES["train"]["object"]
    return group[int(rng.integers(len(group)))].format(obj=name)


def _part_command(rng: np.random.Generator, name: str, parts: Sequence[str]) -> str:
    """A ``part`` command: the part drawn first, then the template (the shipped order)."""
    part = parts[int(rng.integers(len(parts)))]
    group = TEMPLATES["train"]["part"]
    return group[int(rng.integers(len(group)))].format(obj=name, part=part)


def _reference(text: str, voice: str, seed: int) -> dict:
    return {"text": text, "voice": voice, "seed": seed % 2**31, "condition": "clean"}


def category_speech(
    n: int, voice: str, seed: int = 0, categories: Sequence[Category] | None = None
) -> list[dict]:
    """``n`` speech references of KD-only commands over the benchmark's categories, seen and
    unseen: a category uniformly, one of its phrases, then half an ``object`` template, half
    a ``part`` one with one of the category's own grasp parts (``object`` if it has none).
    """
    cats = list(categories or load_categories())
    out = []
    for i in range(n):
        s = stable_seed("categories", seed, i)
        rng = np.random.default_rng(s)
        cat = cats[int(rng.integers(len(cats)))]
        name = cat.phrases[int(rng.integers(len(cat.phrases)))].lower()
        if rng.random() < 0.5 and cat.grasp_parts:
            text = _part_command(rng, name, [spoken(p) for p in cat.grasp_parts])
        else:
            text = _object_command(rng, name)
        out.append(_reference(text, voice, s))
    return out
