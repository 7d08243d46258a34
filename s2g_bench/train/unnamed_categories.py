"""Seen categories that training never names, so the fusion may learn mutual exclusivity.

Every object of a train scene belongs to a category whose name the teacher learns, so it
never meets an object that no known word claims, which is what an unseen category is at test
time. Its misses on unseen targets land on seen objects at the scenes' own rate
(``benchmarks/teacher_breakdown.py``'s ``missed_to``). Here a few seen categories stand in for
unseen ones throughout the run: whenever one is the target, its spoken name in the command is
replaced by a word naming nothing in the benchmark (one of
:func:`~s2g_bench.models.vocabulary.novel_words`, fixed per sample), with the same ground truth.
Their objects stay in the scenes as distractors of every other command. This is a probe of
mutual exclusivity (Gandhi and Lake, 2020), not a recipe to ship: the held-out categories'
names are never trained, so seen success falls on them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from s2g_bench.errors import ConfigError
from s2g_bench.models.vocabulary import benchmark_words, novel_words
from s2g_bench.sim.objects import categories
from s2g_bench.train.group_commands import group_instruction


def unnamed_categories(count: int, seed: int) -> tuple[str, ...]:
    """``count`` seen categories drawn by ``(seed, 6)``, sorted.

    Raises:
        ConfigError: If ``count`` leaves no seen category named.
    """
    seen = categories("seen")
    if not 0 <= count < len(seen):
        raise ConfigError(f"unnamed_categories must be in [0, {len(seen) - 1}], got {count}")
    picks = np.random.default_rng([seed, 6]).choice(len(seen), size=count, replace=False)
    return tuple(sorted(seen[int(i)] for i in picks))


def unnamed_instructions(
    samples: Sequence[dict], unnamed: Sequence[str], seed: int
) -> list[str | None]:
    """For each sample whose target is in ``unnamed``, its command with the spoken name
    replaced by a novel word (drawn by ``(seed, 7)``); None for the others.

    Args:
        samples: :class:`~s2g_bench.data.dataset.GraspDataset` samples (``target``,
            ``instruction``).
        unnamed: The categories never named (:func:`unnamed_categories`).
        seed: The run's seed.
    """
    words = novel_words(benchmark_words(s["instruction"] for s in samples))
    if not words:
        raise ConfigError("no novel words left to name the unnamed categories with")
    picks = np.random.default_rng([seed, 7]).integers(len(words), size=len(samples))
    held = set(unnamed)
    out: list[str | None] = []
    for s, pick in zip(samples, picks, strict=True):
        if s["target"] not in held:
            out.append(None)
            continue
        text = group_instruction(s["instruction"], s["target"], words[int(pick)])
        if text is None:
            raise ConfigError(f"no spoken name of {s['target']} in {s['instruction']!r}")
        out.append(text)
    return out
