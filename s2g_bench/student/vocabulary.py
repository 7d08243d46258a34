"""KD-only commands over a wider object vocabulary than the benchmark's categories.

The grasp data name only the seen categories, so a projector trained on them alone never
hears any other object name and maps unseen names poorly (the teacher's MiniLM encoder was
pretrained on all of English). The KD loss needs no grasp label: the teacher's [CLS] of any
(image, text) pair is a target. These commands ("pick up the whisk", "grasp the lantern by
its handle") name everyday objects from ``assets/objects/vocabulary.txt``, a hand-written
LVIS-like list, after dropping every line that contains a benchmark category's name or
synonym, seen or unseen, as whole words (so "honey jar" goes, "jar" being unseen, while
"hairbrush" stays). Unseen categories thus stay unheard; only their sub-words may recur.

Command ``i`` is drawn from ``stable_seed("vocabulary", seed, i)`` alone, so the first N of a
longer list are the N of a shorter one (the data-size ablation takes prefixes).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from s2g_bench.errors import ConfigError
from s2g_bench.paths import asset_path
from s2g_bench.speech.cache import stable_seed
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


def vocabulary_speech(
    n: int, voice: str, seed: int = 0, names: Sequence[str] | None = None
) -> list[dict]:
    """``n`` speech references (``{"text", "voice", "seed", "condition"}``) of KD-only commands.

    Half use the train ``object`` templates, half the ``part`` ones with a part drawn from
    the seen categories' grasp parts (the unseen ones' parts stay unheard too).
    """
    names = tuple(names or load_vocabulary())
    parts = sorted(
        {spoken(p) for c in load_categories() if c.split == "seen" for p in c.grasp_parts}
    )
    out = []
    for i in range(n):
        s = stable_seed("vocabulary", seed, i)
        rng = np.random.default_rng(s)
        name = names[int(rng.integers(len(names)))]
        if rng.random() < 0.5:
            group = TEMPLATES["train"]["object"]
            text = group[int(rng.integers(len(group)))].format(obj=name)
        else:
            group = TEMPLATES["train"]["part"]
            part = parts[int(rng.integers(len(parts)))]
            text = group[int(rng.integers(len(group)))].format(obj=name, part=part)
        out.append({"text": text, "voice": voice, "seed": s % 2**31, "condition": "clean"})
    return out
