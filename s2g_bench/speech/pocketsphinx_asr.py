"""pocketsphinx 5 as a second, classic ASR for a second cascade.

The PyPI wheel ships the US English acoustic model, dictionary and language model. With its
general language model it transcribes synthetic speech poorly; with a JSGF grammar of the
exact commands (:func:`s2g_bench.speech.commands.jsgf_grammar`) it can only answer with a
well-formed command, which is how a classic command-and-control system would be set up. Audio
is converted to int16 with rounding (truncation triples the grammar WER) after a fixed,
seeded dither of 16 LSB RMS (-66 dBFS): espeak-ng's output holds runs of exact zeros, which
break pocketsphinx's features (WER on 16 clean espeak_us_m3 commands: 61% without, 3.5% with;
joe 2.7% either way). Compounds missing
from the dictionary (``wineglass``) get the phones of their halves; phrases with other unknown
words (``capsicum``) are left out of the grammar with a warning. Every clip is decoded from the
fresh decoder's cepstral mean and noise statistics, so its transcript does not depend on what
the decoder heard before.
"""

from __future__ import annotations

import re
import threading
import warnings
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from s2g_bench.errors import ConfigError
from s2g_bench.sim.catalog import Category
from s2g_bench.speech.audio import SAMPLE_RATE, prepare, to_int16
from s2g_bench.speech.commands import jsgf_grammar, vocabulary, words

DITHER = 16 / 32768  # RMS of the Gaussian dither added before int16 conversion


class PocketsphinxASR:
    """pocketsphinx decoding, with a command grammar or the general language model.

    Args:
        categories: objects whose commands the grammar accepts; None uses the general
            US English language model instead.
        **options: pocketsphinx decoder options (``beam``, ``wbeam``...).
    """

    def __init__(self, categories: Sequence[Category] | None = None, **options: object) -> None:
        from pocketsphinx import Decoder

        self._lock = threading.Lock()
        if categories is None:
            self.decoder = Decoder(samprate=SAMPLE_RATE, loglevel="FATAL", **options)
            self.mode = "lm"
            self._cmn = self.decoder.get_cmn(False)
            return
        options = {"bestpath": False, **options}
        self.decoder = Decoder(samprate=SAMPLE_RATE, lm=None, loglevel="FATAL", **options)
        for word in vocabulary(categories):
            self._add_compound(word)
        self.dropped: dict[str, list[str]] = {}  # category -> phrases left out of the grammar
        known = [k for k in (self._speakable(c) for c in categories) if k is not None]
        if self.dropped:
            warnings.warn(
                f"pocketsphinx grammar leaves out phrases with words not in its dictionary: {self.dropped}",
                stacklevel=2,
            )
        if not known:
            raise ConfigError("no category can be spoken with pocketsphinx's dictionary")
        missing = [w for w in vocabulary(known) if self.decoder.lookup_word(w) is None]
        if missing:  # template words only (categories with OOV words were dropped)
            raise ConfigError(f"pocketsphinx's dictionary lacks template words: {missing}")
        try:
            self.decoder.add_jsgf_string("commands", jsgf_grammar(known))
        except ValueError as exc:
            raise ConfigError(f"pocketsphinx rejected the command grammar: {exc}") from exc
        self.decoder.activate_search("commands")
        self.mode = "grammar"
        self._cmn = self.decoder.get_cmn(False)  # the fresh decoder's cepstral mean

    def _add_compound(self, word: str) -> None:
        """Gives an out-of-dictionary compound (``wineglass``) the phones of its two halves."""
        if self.decoder.lookup_word(word) is not None:
            return
        for i in range(2, len(word) - 1):
            head, tail = self.decoder.lookup_word(word[:i]), self.decoder.lookup_word(word[i:])
            if head is not None and tail is not None:
                self.decoder.add_word(word, f"{head} {tail}", True)
                return

    def _speakable(self, category: Category) -> Category | None:
        """The category without the phrases and parts that have words outside the dictionary."""

        def ok(phrase: str) -> bool:
            return all(self.decoder.lookup_word(w) is not None for w in words(phrase))

        phrases = [p for p in category.phrases if ok(p)]
        parts = tuple(p for p in category.grasp_parts if ok(p))
        dropped = [p for p in (*category.phrases, *category.grasp_parts) if not ok(p)]
        if dropped:
            self.dropped[category.name] = dropped
        if not phrases:
            return None
        return replace(
            category, display_name=phrases[0], synonyms=tuple(phrases[1:]), grasp_parts=parts
        )

    def transcribe(self, audio: np.ndarray, sample_rate: int = SAMPLE_RATE) -> str:
        """Returns the transcript ('' when the grammar matches nothing)."""
        x = prepare(audio, sample_rate)
        x = x + DITHER * np.random.default_rng(0).standard_normal(len(x)).astype(np.float32)
        pcm = to_int16(x).tobytes()
        with self._lock:
            # Back to a fresh decoder's state: the cepstral mean (which each utterance updates)
            # and the noise statistics, so a clip's transcript is the same whatever was decoded
            # before (one babble clip was "grab the mug" fresh, "pick up the felt pen" after ten
            # others). Cheaper than a new Decoder (0.2 s a clip).
            self.decoder.set_cmn(self._cmn)
            self.decoder.start_stream()
            self.decoder.start_utt()
            self.decoder.process_raw(pcm, full_utt=True)
            self.decoder.end_utt()
            hyp = self.decoder.hyp()
        text = hyp.hypstr if hyp is not None else ""
        return re.sub(r"\(\d+\)", "", text).strip()  # drop alternate-pronunciation marks
