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

:func:`with_sequences` turns a share of them into the multi-object task's two-name commands
("grasp the mug then the kettle"), so a student also learns to read a whole sequence from the
teacher, which reads it from its text.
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


def _phrase(rng: np.random.Generator, cat: Category) -> str:
    return cat.phrases[int(rng.integers(len(cat.phrases)))].lower()


def with_sequences(
    refs: Sequence[dict],
    samples: Sequence[dict],
    share: float,
    seed: int = 0,
    categories: Sequence[Category] | None = None,
) -> list[dict]:
    """``refs`` with about ``share`` of them replaced by two-name sequence commands.

    Command ``i`` goes with train sample ``i``'s image, so its sequence names that sample's
    target and a second object: half the time another object of the same scene (both on the
    table, as at a sequence's first step), otherwise a category that is not in the scene (one
    already grasped, as at its last step); the two are said in either order, in a ``train``
    sequence template. Each choice is drawn from ``stable_seed("sequence", seed, i)`` alone, so
    ``share=0`` returns ``refs`` unchanged and a prefix of ``refs`` keeps its sequences.

    Args:
        refs: Speech references from :func:`category_speech`; ``len(refs) <= len(samples)``.
        samples: The train split's samples (``target`` a category name, ``scene`` an index).
        share: Probability in [0, 1] that a command becomes a sequence.
        seed: The run's seed.
        categories: The categories (default: the benchmark's).
    """
    cats = list(categories or load_categories())
    by_name = {c.name: c for c in cats}
    in_scene: dict[int, set[str]] = {}
    for s in samples:
        in_scene.setdefault(int(s["scene"]), set()).add(s["target"])
    group = TEMPLATES["train"]["sequence"]
    out = []
    for i, ref in enumerate(refs):
        rng = np.random.default_rng(stable_seed("sequence", seed, i))
        if not rng.random() < share:
            out.append(dict(ref))
            continue
        target = samples[i]["target"]
        present = sorted(in_scene[int(samples[i]["scene"])] - {target})
        if present and rng.random() < 0.5:
            other = by_name[present[int(rng.integers(len(present)))]]
        else:
            absent = [c for c in cats if c.name not in in_scene[int(samples[i]["scene"])]]
            other = absent[int(rng.integers(len(absent)))]
        names = [_phrase(rng, by_name[target]), _phrase(rng, other)]
        if rng.random() < 0.5:
            names.reverse()
        template = group[int(rng.integers(len(group)))]
        out.append({**ref, "text": template.format(obj=names[0], obj2=names[1])})
    return out
