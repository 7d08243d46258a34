"""The cascade's ASRs by name, and WER.

=====================  ==============================================================
name                   what
=====================  ==============================================================
``whisper``            Whisper tiny.en (int8), prompted with example commands and object names
``whisper_noprompt``   the same without a prompt
``whisper_fast``       Whisper tiny.en (int8) on the command plus 10 s, not 30 s, greedy, with
                       repetition controls, the same prompt (:mod:`~s2g_bench.speech.whisper_fast`)
``pocketsphinx``       pocketsphinx with a JSGF grammar of the exact commands
``pocketsphinx_lm``    pocketsphinx with its general US English language model
=====================  ==============================================================

The prompt and the grammar need the object categories; without them (``None``)
``whisper``, ``whisper_fast`` and ``pocketsphinx`` fall back to their unprompted / language-model forms.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Protocol

import numpy as np

from s2g_bench.errors import ConfigError
from s2g_bench.sim.catalog import Category
from s2g_bench.speech.commands import vocabulary, words

ASR_NAMES = ("whisper", "whisper_noprompt", "whisper_fast", "pocketsphinx", "pocketsphinx_lm")


class Transcriber(Protocol):
    def transcribe(self, audio: np.ndarray, sample_rate: int = 16_000) -> str: ...


def get_transcriber(name: str, categories: Sequence[Category] | None = None) -> Transcriber:
    """Returns the ASR called ``name`` (see the module table), loaded once per process."""
    if name not in ASR_NAMES:
        raise ConfigError(f"unknown ASR {name!r}; choose one of {', '.join(ASR_NAMES)}")
    cats = tuple(categories) if categories is not None else None
    return _load(name, cats)


@lru_cache(maxsize=8)
def _load(name: str, categories: tuple[Category, ...] | None) -> Transcriber:
    if name.startswith("whisper"):
        from s2g_bench.speech.whisper_ct2 import DecodeOptions, WhisperASR, command_prompt

        prompt = (
            command_prompt([c.display_name for c in categories])
            if name != "whisper_noprompt" and categories
            else None
        )
        if name == "whisper_fast":
            from s2g_bench.speech.whisper_fast import FastDecodeOptions, WhisperFastASR

            return WhisperFastASR("int8", options=FastDecodeOptions(initial_prompt=prompt))
        return WhisperASR("int8", options=DecodeOptions(initial_prompt=prompt))
    from s2g_bench.speech.pocketsphinx_asr import PocketsphinxASR

    return PocketsphinxASR(categories if name == "pocketsphinx" else None)


def compound_map(categories: Sequence[Category]) -> dict[str, str]:
    """Spaced spellings of compounds that the categories also write joined.

    ``"tooth brush"`` -> ``"toothbrush"`` when both are names of an object: an ASR that writes
    either has heard the same word, so WER should not count it.
    """
    said = [" ".join(words(p)) for c in categories for p in c.phrases]
    joined = set(vocabulary(categories))
    return {p: p.replace(" ", "") for p in said if " " in p and p.replace(" ", "") in joined}


def normalize_text(text: str, compounds: Mapping[str, str] | None = None) -> str:
    """Lowercase words for WER: punctuation and hyphens become spaces, compounds joined."""
    text = " ".join(re.sub(r"[^a-z0-9']+", " ", text.lower()).split())
    for spaced, joined in (compounds or {}).items():
        text = re.sub(rf"\b{spaced}\b", joined, text)
    return text


def word_errors(
    reference: str, hypothesis: str, compounds: Mapping[str, str] | None = None
) -> tuple[int, int]:
    """(word edits by Levenshtein distance, reference words), on normalised text."""
    r, h = (
        normalize_text(reference, compounds).split(),
        normalize_text(hypothesis, compounds).split(),
    )
    row = list(range(len(h) + 1))
    for i, rw in enumerate(r, 1):
        prev, row[0] = row[0], i
        for j, hw in enumerate(h, 1):
            prev, row[j] = row[j], min(row[j] + 1, row[j - 1] + 1, prev + (rw != hw))
    return row[-1], len(r)


def word_error_rate(
    references: Sequence[str], hypotheses: Sequence[str], compounds: Mapping[str, str] | None = None
) -> float:
    """Corpus WER: total word edits over total reference words (see :func:`normalize_text`)."""
    if len(references) != len(hypotheses):
        raise ConfigError(f"{len(references)} references but {len(hypotheses)} hypotheses")
    edits = total = 0
    for ref, hyp in zip(references, hypotheses, strict=True):
        e, n = word_errors(ref, hyp, compounds)
        edits, total = edits + e, total + n
    return edits / max(total, 1)
