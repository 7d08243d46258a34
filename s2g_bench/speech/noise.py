"""Noise sources: stationary coloured noise, babble, and competing talkers.

* **stationary**: Gaussian noise with a power spectrum falling as 1/f^a (a drawn in 0.5..1.5,
  between pink and brown: ventilation, fans, traffic), optionally with mains hum.
* **babble**: a crowd (24 talkers) spread over three positions in the room.
* **talker**: one competing voice (a person nearby).
* **music**: synthetic music (plucked harmonic notes and chords, soft percussion).
* **television**: music with a presenter's voice 10 dB below it, from one point in the room:
  the point-source interferer.

Babble and competing talkers say neutral sentences with espeak-ng voices that are not in the
voice bank (none of them is a command, none is the training voice); the sentences are made
once and cached.
"""

from __future__ import annotations

from typing import cast

import numpy as np

from s2g_bench.speech.audio import SAMPLE_RATE, resample
from s2g_bench.speech.cache import ArrayCache, content_key

BABBLE_SENTENCES = (
    "the meeting has been moved to thursday afternoon",
    "could you send me the report before lunch",
    "it looks like it is going to rain again tonight",
    "we ran out of coffee in the kitchen this morning",
    "the train was twenty minutes late today",
    "i think the printer on the second floor is broken",
    "have you seen the new schedule for next week",
    "my sister is visiting us over the weekend",
    "the parking lot was completely full at nine",
    "let us talk about the budget after the break",
    "he said the package would arrive on monday",
    "the music in that restaurant was far too loud",
)
BABBLE_VOICES = ("en+m1", "en-us+f3", "en+m5", "en-us+f4", "en+m2", "en-029+f1")


def stationary(rng: np.random.Generator, n: int, hum: bool | None = None) -> np.ndarray:
    """(n,) float32 coloured Gaussian noise with unit RMS; ``hum`` adds 50/60 Hz harmonics."""
    slope = rng.uniform(0.5, 1.5)  # power ~ 1 / f^slope
    spectrum = rng.standard_normal(n // 2 + 1) + 1j * rng.standard_normal(n // 2 + 1)
    freqs = np.fft.rfftfreq(n, 1.0 / SAMPLE_RATE)
    spectrum *= 1.0 / np.maximum(freqs, 20.0) ** (slope / 2.0)
    x = np.fft.irfft(spectrum, n)
    if hum if hum is not None else rng.random() < 0.3:
        t = np.arange(n) / SAMPLE_RATE
        base = rng.choice([50.0, 60.0])
        x = x / np.std(x) + sum(
            0.3 / k * np.sin(2 * np.pi * base * k * t + rng.uniform(0, 6.3)) for k in (1, 2, 3)
        )
    return (x / max(float(np.std(x)), 1e-12)).astype(np.float32)


_BABBLE: list[np.ndarray] | None = None


def babble_clips() -> list[np.ndarray]:
    """The competing-talker sentences, 16 kHz, unit RMS (made once, cached on disk)."""
    global _BABBLE
    if _BABBLE is None:
        from s2g_bench.speech import tts_espeak
        from s2g_bench.speech.tts_espeak import EspeakParams

        cache = ArrayCache("babble")
        clips = []
        for i, sentence in enumerate(BABBLE_SENTENCES):
            params = EspeakParams(
                voice=BABBLE_VOICES[i % len(BABBLE_VOICES)], rate=150 + 10 * (i % 4)
            )
            key = content_key(kind="babble", text=sentence, params=vars(params))

            def make(sentence: str = sentence, params: EspeakParams = params) -> np.ndarray:
                x = resample(
                    tts_espeak.synthesize(sentence, params), tts_espeak.SAMPLE_RATE, SAMPLE_RATE
                )
                return x / np.sqrt(np.mean(x**2))

            clips.append(cache.get_or_make(key, make).astype(np.float32))
        _BABBLE = clips
    return _BABBLE


def talker(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n,) one competing talker: random sentences back to back with short gaps, from a random start."""
    clips = babble_clips()
    pieces, total = [], 0
    while total < n + SAMPLE_RATE:
        clip = clips[int(rng.integers(len(clips)))]
        gap = np.zeros(int(rng.uniform(0.05, 0.3) * SAMPLE_RATE), dtype=np.float32)
        pieces += [clip, gap]
        total += len(clip) + len(gap)
    stream = np.concatenate(pieces)
    start = int(rng.integers(0, len(stream) - n))
    return stream[start : start + n]


def babble(rng: np.random.Generator, n: int, rirs: np.ndarray, talkers: int = 24) -> np.ndarray:
    """(n,) unit-RMS crowd babble: ``talkers`` voices spread over the positions of ``rirs`` (K, L)."""
    from scipy.signal import fftconvolve

    groups = np.zeros((len(rirs), n), dtype=np.float64)
    for i in range(talkers):  # talkers at one position share one convolution
        groups[i % len(rirs)] += talker(rng, n) * rng.uniform(0.6, 1.0)
    # cast: sum's start value 0 types the result as ``ndarray | int``; there is at least one rir.
    mix = cast(np.ndarray, sum(fftconvolve(g, h)[:n] for g, h in zip(groups, rirs, strict=True)))
    return (mix / max(float(np.std(mix)), 1e-12)).astype(np.float32)


def music(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n,) unit-RMS synthetic music: notes of a random key, chords, soft noise percussion."""
    t_note = np.arange(int(0.6 * SAMPLE_RATE)) / SAMPLE_RATE
    out = np.zeros(n + len(t_note), dtype=np.float64)
    root = 110.0 * 2 ** (rng.integers(0, 12) / 12)
    scale = np.array([0, 2, 4, 5, 7, 9, 11, 12, 14, 16])
    beat = rng.uniform(0.18, 0.35) * SAMPLE_RATE  # seconds per beat -> samples
    pos = 0.0
    while pos < n:
        voices = 1 + int(rng.random() < 0.4) * 2  # a note or a triad
        degree = int(rng.integers(len(scale) - 4))
        for v in range(voices):
            f0 = root * 2 ** (scale[degree + 2 * v] / 12) * (2 if rng.random() < 0.5 else 1)
            decay = np.exp(-t_note * rng.uniform(3.0, 8.0))
            tone = sum(
                np.sin(2 * np.pi * f0 * k * t_note) / k**1.5 for k in range(1, 7) if f0 * k < 7000
            )
            out[int(pos) : int(pos) + len(t_note)] += tone * decay * rng.uniform(0.5, 1.0)
        if rng.random() < 0.5:  # a soft hit
            hit = rng.standard_normal(800) * np.exp(-np.arange(800) / 120.0) * 0.5
            out[int(pos) : int(pos) + 800] += hit
        pos += beat * int(rng.integers(1, 3))
    x = out[:n]
    return (x / max(float(np.std(x)), 1e-12)).astype(np.float32)


def television(rng: np.random.Generator, n: int, voice_db: float = -10.0) -> np.ndarray:
    """(n,) unit-RMS TV sound: music under a presenter's voice ``voice_db`` below it."""
    voice = talker(rng, n)
    voice = voice / max(float(np.std(voice)), 1e-12)
    x = music(rng, n) + 10 ** (voice_db / 20) * voice
    return (x / max(float(np.std(x)), 1e-12)).astype(np.float32)
