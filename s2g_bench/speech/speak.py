"""Speaking a command: a voice, then a room. The entry point the envs call.

``speak_command(text, voice, condition, seed)`` is a pure function of its arguments: the same
four give the same waveform bit for bit, in any process (Piper's noise is fed from the seed,
espeak-ng runs in a fresh process, rooms and noise are drawn from seeded generators, and the
clean utterances are cached by content hash).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from s2g_bench.seeding import stable_seed
from s2g_bench.speech import acoustics, voices
from s2g_bench.speech.audio import SAMPLE_RATE

CONDITION_NAMES = tuple(acoustics.CONDITIONS)
# Fixed observation size: the longest command measured (heldout sequence of the two longest
# object names, joe_deep) lasts 4.7 s clean, plus 0.4 s of lead-in and 0.5 s of tail.
MAX_SPEECH_SAMPLES = 8 * SAMPLE_RATE
# The longest command text spoken: the grammar's longest is under 100 characters; 2,000 made a
# 102 s clip that no observation holds.
MAX_TEXT_CHARS = 300


def speak_command(
    text: str,
    voice: str = "joe",
    condition: str = "clean",
    seed: int = 0,
) -> tuple[np.ndarray, int]:
    """Speaks ``text`` with ``voice`` in acoustic ``condition``.

    Args:
        text: the command.
        voice: a voice name (see :func:`s2g_bench.speech.voices.list_voices`).
        condition: ``"clean"``, ``"stationary"``, ``"reverberant"``, ``"babble"`` or
            ``"point_source"``.
        seed: drives the voice's sampling noise and the room, noise and lead-in.

    Returns:
        ``(waveform, 16000)``: (N,) float32 in [-1, 1] at 16 kHz.

    Raises:
        UnknownObjectError: for an unknown voice or condition.
        ConfigError: for text over ``MAX_TEXT_CHARS`` characters or a negative seed.
    """
    from s2g_bench.errors import ConfigError

    acoustics.get_condition(condition)  # fail fast, before synthesis
    if len(text) > MAX_TEXT_CHARS:
        raise ConfigError(
            f"text to speak must be at most {MAX_TEXT_CHARS} characters, got {len(text)}"
        )
    if int(seed) < 0:
        raise ConfigError(f"seed must be >= 0, got {seed}")
    clean = voices.synthesize(text, voice, seed=int(seed))
    return acoustics.apply_seeded(clean, condition, seed), SAMPLE_RATE


class SpeechSampler:
    """Draws (voice, condition) per command for an env or a dataset, reproducibly.

    Args:
        voice_set: a selection for :func:`~s2g_bench.speech.voices.resolve_voices`
            (``"training"``, ``"unseen"``, ``"all"`` or names).
        conditions: condition names to draw from, or ``"all"`` (clean included).
    """

    def __init__(
        self, voice_set: str | Sequence[str] = "training", conditions: str | Sequence[str] = "clean"
    ) -> None:
        self.voices = voices.resolve_voices(voice_set)
        names = (
            CONDITION_NAMES
            if conditions == "all"
            else ((conditions,) if isinstance(conditions, str) else tuple(conditions))
        )
        for name in names:
            acoustics.get_condition(name)
        self.conditions = tuple(names)

    def draw(self, seed: int) -> tuple[str, str]:
        """The (voice, condition) for ``seed``."""
        rng = np.random.default_rng(stable_seed("sampler", int(seed)))
        return self.voices[int(rng.integers(len(self.voices)))], self.conditions[
            int(rng.integers(len(self.conditions)))
        ]

    def speak(self, text: str, seed: int) -> tuple[np.ndarray, int, str, str]:
        """``(waveform, 16000, voice, condition)`` for ``text`` and ``seed``."""
        voice, condition = self.draw(seed)
        wave, rate = speak_command(text, voice, condition, seed)
        return wave, rate, voice, condition


def pad_to(wave: np.ndarray, max_samples: int = MAX_SPEECH_SAMPLES) -> tuple[np.ndarray, int]:
    """Zero-pads (or raises if longer) to a fixed size for an observation: ``(padded, length)``."""
    from s2g_bench.errors import AudioError

    if len(wave) > max_samples:
        raise AudioError(f"speech of {len(wave)} samples exceeds the maximum of {max_samples}")
    out = np.zeros(max_samples, dtype=np.float32)
    out[: len(wave)] = wave
    return out, len(wave)
