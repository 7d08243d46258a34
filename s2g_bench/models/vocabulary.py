"""The words a novel name may be: MiniLM's vocabulary less every word the benchmark uses.

Probes of how the teacher reads names it was never taught (``train-teacher --distill-novel``,
``--unnamed-categories``, ``generate --oddments``) draw their names from :func:`novel_words` of
:func:`benchmark_words`.
"""

from __future__ import annotations

import re
from collections.abc import Iterable


def novel_words(exclude: Iterable[str]) -> list[str]:
    """Whole words of MiniLM's WordPiece vocabulary that are neither one of ``exclude`` (lower
    case) nor its plural, in vocabulary order: plain ASCII letters, 4 to 12 of them, past
    BERT's first 2,000 entries (padding, unused slots, single characters and the commonest
    function words)."""
    from s2g_bench.models.text_encoder import shared_text_encoder

    excluded = {f"{w.lower()}{end}" for w in exclude for end in ("", "s", "es")}  # plurals too
    vocab = shared_text_encoder().tokenizer.get_vocab()
    return [
        w
        for w, i in sorted(vocab.items(), key=lambda item: item[1])
        if i >= 2000 and re.fullmatch(r"[a-z]{4,12}", w) and w not in excluded
    ]


def benchmark_words(instructions: Iterable[str]) -> set[str]:
    """Every word of the benchmark's category names, display names and synonyms (seen and
    unseen alike) and of ``instructions``: the words a novel name must not be."""
    from s2g_bench.sim.objects.library import load_categories

    texts = list(instructions)
    for c in load_categories():
        texts += [c.name.replace("_", " "), c.display_name, *c.synonyms]
    return {w for t in texts for w in re.findall(r"[a-z]+", t.lower())}
