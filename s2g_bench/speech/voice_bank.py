"""The voice bank's records: the built-in voices and the registry user voices join.

Sets (the paper trains on one clean voice and tests on seven unseen ones):

* ``training``: ``joe``, the neural Piper voice ``en_US-joe-medium`` with its own scales.
* ``unseen``: four speakers derived from the same Piper model, made to sound like other people
  (vocal-tract/pitch shift by resampling, tempo by Piper's length scale, more or less prosodic
  variation by its noise scales), and four espeak-ng formant-synthesis voices of other accents
  and variants. They are never used for training. The derived speakers test speaker variation
  around the training voice; the espeak-ng voices test a different synthesiser altogether and
  are much harder for ASR (see ``benchmarks/speech_bench.py`` for measured WER).
* ``user``: voices a user registers (an external TTS command or a folder of recordings, see
  :mod:`s2g_bench.speech.user_voices`, which registers them here).

Lookups and synthesis are :mod:`s2g_bench.speech.voices`, which sits above both this module and
:mod:`~s2g_bench.speech.user_voices` and has the latter register ``$S2G_USER_VOICES`` first.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from s2g_bench.errors import ConfigError
from s2g_bench.speech.tts_espeak import EspeakParams
from s2g_bench.speech.tts_piper import PiperParams

VOICE_SETS = ("training", "unseen", "user")


@dataclass(frozen=True)
class Voice:
    """A named voice.

    Attributes:
        name: its identifier (``joe``, ``espeak_us_m3``...).
        engine: ``"piper"``, ``"espeak"``, ``"command"`` or ``"folder"``.
        split: ``"training"``, ``"unseen"`` or ``"user"``.
        description: what it sounds like.
        piper: Piper scales (engine ``piper``).
        shift: pitch and formant factor of a derived Piper speaker (> 1 is higher, 1 is none).
        espeak: espeak-ng settings (engine ``espeak``).
        synth: for user voices, a function ``(text, seed) -> (samples, rate)``.
        spec: JSON-serializable settings of a user voice, part of its cache key.
    """

    name: str
    engine: str
    split: str
    description: str
    piper: PiperParams | None = None
    shift: float = 1.0
    espeak: EspeakParams | None = None
    synth: Callable[[str, int], tuple[np.ndarray, int]] | None = field(default=None, compare=False)
    spec: dict[str, Any] | None = field(default=None, compare=False)


def _piper(name: str, split: str, description: str, shift: float = 1.0, **scales: float) -> Voice:
    return Voice(name, "piper", split, description, piper=PiperParams(**scales), shift=shift)


def _espeak(name: str, description: str, **settings: Any) -> Voice:
    return Voice(name, "espeak", "unseen", description, espeak=EspeakParams(**settings))


BUILTIN_VOICES: tuple[Voice, ...] = (
    _piper("joe", "training", "Piper en_US-joe-medium, its default scales (American male)"),
    _piper(
        "joe_bright",
        "unseen",
        "joe, pitch and formants up 12%, livelier prosody",
        shift=1.12,
        noise_scale=0.8,
    ),
    _piper(
        "joe_deep",
        "unseen",
        "joe, pitch and formants down 10%, a little slower",
        shift=0.90,
        length_scale=1.08,
    ),
    _piper(
        "joe_fast",
        "unseen",
        "joe, 22% shorter utterances, more varied timing",
        length_scale=0.78,
        noise_w=1.0,
    ),
    _piper(
        "joe_slow",
        "unseen",
        "joe, 25% longer utterances, flatter, pitch and formants up 5%",
        shift=1.05,
        length_scale=1.25,
        noise_scale=0.4,
        noise_w=0.4,
    ),
    _espeak(
        "espeak_us_m3", "espeak-ng American English, male variant m3", voice="en-us+m3", rate=150
    ),
    _espeak(
        "espeak_gb_f2",
        "espeak-ng British English, female variant f2",
        voice="en+f2",
        rate=150,
        pitch=60,
    ),
    _espeak(
        "espeak_us_klatt",
        "espeak-ng American English, Klatt synthesiser",
        voice="en-us+klatt",
        rate=145,
    ),
    _espeak(
        "espeak_sc_m7",
        "espeak-ng Scottish English, male variant m7, lower",
        voice="en-gb-scotland+m7",
        rate=140,
        pitch=40,
    ),
)

_REGISTRY: dict[str, Voice] = {v.name: v for v in BUILTIN_VOICES}


def register_voice(voice: Voice, *, replace: bool = False) -> None:
    """Adds a voice to the registry (user voices use :mod:`~s2g_bench.speech.user_voices`)."""
    if voice.split not in VOICE_SETS:
        raise ConfigError(f"voice split must be one of {VOICE_SETS}, got {voice.split!r}")
    if any(voice.name == b.name for b in BUILTIN_VOICES):
        raise ConfigError(f"{voice.name!r} is a built-in voice; choose another name")
    if voice.name in _REGISTRY and not replace:
        raise ConfigError(f"voice {voice.name!r} already exists; pass replace=True to overwrite it")
    _REGISTRY[voice.name] = voice


def registered_voices() -> Mapping[str, Voice]:
    """Every registered voice by name, in registration order (a read-only view)."""
    return MappingProxyType(_REGISTRY)
