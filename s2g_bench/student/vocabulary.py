"""KD-only commands over an open object vocabulary, beyond the grasp data's seen categories.

The grasp data name only the seen categories, so a projector trained on them alone never
hears any other object name and maps unseen names poorly, while the text teacher's MiniLM and
the Whisper cascade's decoder both know every English name from their pretraining. The KD loss
needs no grasp label: the teacher's [CLS] of any (image, text) pair is a target. These
commands ("pick up the whisk", "grasp the lantern by its handle") name:

- ``"others"``: everyday objects from ``assets/objects/vocabulary.txt``, a hand-written
  LVIS-like list, after dropping every line that contains a benchmark category's name or
  synonym, seen or unseen, as whole words (so "honey jar" goes, "jar" being unseen, while
  "hairbrush" stays). Measured: no gain on unseen categories (the sound of an unheard name
  does not tell its meaning).
- ``"all"``: those names and every category's phrases, the unseen ones included, as an
  open vocabulary would. The training images are the train split's, which hold seen
  categories only, so no unseen object's image or grasp label reaches training: the student
  learns the unseen names as words, as the baselines' language models did in pretraining (the
  pocketsphinx cascade's grammar lists them too). Parts come from the seen categories only.
- ``"categories"``: the benchmark's own vocabulary, drawn as its commands are: a category
  (seen or unseen) uniformly, one of its phrases, and for half the commands one of its own
  grasp parts, so the unseen categories' parts ("ear cup", "lip") are heard as words too.
  With 16 of the 54 categories unseen, about 30% of these commands name an unseen one,
  against under 10% under ``"all"`` (46 of its 481 names; most of the others never occur in
  a test command). Still no unseen image or grasp label: only words.

Command ``i`` is drawn from ``stable_seed("vocabulary", seed, i)`` alone (``"categories"``
for that vocabulary), so the first N of a longer list are the N of a shorter one (the
data-size ablation takes prefixes).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from s2g_bench.errors import ConfigError
from s2g_bench.paths import asset_path
from s2g_bench.seeding import stable_seed
from s2g_bench.speech.commands import TEMPLATES, Category, load_categories, spoken, words


def _contains(phrase: list[str], sub: list[str]) -> bool:
    n = len(sub)
    return any(phrase[i : i + n] == sub for i in range(len(phrase) - n + 1))


def load_vocabulary(
    path: str | Path | None = None, categories: Sequence[Category] | None = None
) -> tuple[str, ...]:
    """The object names of ``path`` (one a line, ``#`` comments) that name no category.

    Raises:
        ConfigError: if no name is left.
    """
    path = Path(path) if path is not None else asset_path("objects", "vocabulary.txt")
    banned = [words(p) for c in (categories or load_categories()) for p in c.phrases]
    names: dict[str, None] = {}
    for line in Path(path).read_text().splitlines():
        name = " ".join(line.split("#", 1)[0].split()).lower()
        if name and not any(_contains(words(name), b) for b in banned):
            names[name] = None
    if not names:
        raise ConfigError(f"{path}: no object name outside the benchmark's categories")
    return tuple(names)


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


VOCABULARIES = ("others", "all", "categories")


def vocabulary_names(vocabulary: str = "all") -> tuple[str, ...]:
    """The names KD-only commands say: ``"others"``, those of :func:`load_vocabulary` alone;
    ``"all"``, those and every category phrase, seen and unseen; ``"categories"``, the
    category phrases alone (see the module docstring)."""
    if vocabulary not in VOCABULARIES:
        raise ConfigError(f"vocabulary must be one of {VOCABULARIES}, got {vocabulary!r}")
    phrases = (p.lower() for c in load_categories() for p in c.phrases)
    if vocabulary == "categories":
        return tuple(dict.fromkeys(phrases))
    others = load_vocabulary()
    if vocabulary == "others":
        return others
    return tuple(dict.fromkeys((*phrases, *others)))


def vocabulary_speech(
    n: int, voice: str, seed: int = 0, names: Sequence[str] | None = None
) -> list[dict]:
    """``n`` speech references (``{"text", "voice", "seed", "condition"}``) of KD-only commands
    naming ``names`` (default: ``vocabulary_names("all")``).

    Half use the train ``object`` templates, half the ``part`` ones with a part drawn from
    the seen categories' grasp parts (the unseen ones' parts stay unheard too).
    """
    names = tuple(names or vocabulary_names("all"))
    parts = sorted(
        {spoken(p) for c in load_categories() if c.split == "seen" for p in c.grasp_parts}
    )
    out = []
    for i in range(n):
        s = stable_seed("vocabulary", seed, i)
        rng = np.random.default_rng(s)
        name = names[int(rng.integers(len(names)))]
        if rng.random() < 0.5:
            text = _object_command(rng, name)
        else:
            text = _part_command(rng, name, parts)
        out.append(_reference(text, voice, s))
    return out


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


def kd_speech(vocabulary: str, n: int, voice: str, seed: int = 0) -> list[dict]:
    """The ``n`` KD-only commands of a ``vocabulary`` (one of :data:`VOCABULARIES`)."""
    if vocabulary == "categories":
        return category_speech(n, voice, seed)
    return vocabulary_speech(n, voice, seed, vocabulary_names(vocabulary))
