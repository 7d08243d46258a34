"""The voice bank: named voices, their sets, and clean synthesis at 16 kHz.

Sets (the paper trains on one clean voice and tests on seven unseen ones):

* ``training``: ``joe``, the neural Piper voice ``en_US-joe-medium`` with its own scales.
* ``unseen``: four speakers derived from the same Piper model, made to sound like other people
  (vocal-tract/pitch shift by resampling, tempo by Piper's length scale, more or less prosodic
  variation by its noise scales), and four espeak-ng formant-synthesis voices of other accents
  and variants. They are never used for training. The derived speakers test speaker variation
  around the training voice; the espeak-ng voices test a different synthesiser altogether and
  are much harder for ASR (see ``benchmarks/speech_bench.py`` for measured WER).
* ``user``: voices a user registers (an external TTS command or a folder of recordings, see
  :mod:`s2g_bench.speech.user_voices`).

Every voice gives 16 kHz mono float32 peak-normalised to ``LEVEL``; Piper and espeak-ng output
is cached on disk by content hash, and a derived voice's pitch shift is a polyphase resampling.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from s2g_bench.errors import ConfigError, UnknownObjectError
from s2g_bench.speech import tts_espeak
from s2g_bench.speech.audio import SAMPLE_RATE, resample
from s2g_bench.speech.cache import ArrayCache, content_key
from s2g_bench.speech.tts_espeak import EspeakParams
from s2g_bench.speech.tts_piper import PiperParams, get_engine

LEVEL = 0.9  # peak of every clean utterance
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


def get_voice(name: str) -> Voice:
    """Looks a voice up by name; raises :class:`UnknownObjectError` with the known names."""
    from s2g_bench.speech import user_voices

    user_voices.load_env_voices()
    try:
        return _REGISTRY[name]
    except KeyError:
        raise UnknownObjectError(
            f"unknown voice {name!r}; known: {', '.join(sorted(_REGISTRY))}"
        ) from None


def list_voices(split: str | None = None) -> tuple[str, ...]:
    """Names of the registered voices, in registration order, optionally of one set."""
    from s2g_bench.speech import user_voices

    user_voices.load_env_voices()
    return tuple(v.name for v in _REGISTRY.values() if split is None or v.split == split)


def resolve_voices(selection: str | Sequence[str]) -> tuple[str, ...]:
    """Turns a voice selection into voice names.

    Args:
        selection: ``"training"``, ``"unseen"``, ``"user"``, ``"all"`` (training + unseen +
            user), one voice name, or a list of voice names.

    Raises:
        UnknownObjectError: for a name that is not registered.
        ConfigError: for an empty selection.
    """
    if isinstance(selection, str):
        if selection == "all":
            names = list_voices()
        elif selection in VOICE_SETS:
            names = list_voices(selection)
        else:
            names = (get_voice(selection).name,)
    else:
        names = tuple(get_voice(str(n)).name for n in selection)
    if not names:
        raise ConfigError(f"voice selection {selection!r} holds no voice")
    return tuple(dict.fromkeys(names))


_CACHE: ArrayCache | None = None


def _cache() -> ArrayCache:
    global _CACHE
    if _CACHE is None:
        _CACHE = ArrayCache("tts")
    return _CACHE


def _piper_16k(voice: Voice, text: str, seed: int) -> np.ndarray:
    assert voice.piper is not None
    engine = get_engine()
    p = voice.piper
    # Resampling by `shift` also shortens the speech by `shift`: lengthen it first to keep tempo.
    params = PiperParams(p.length_scale * voice.shift, p.noise_scale, p.noise_w)
    audio = engine.synthesize(text, params, seed)
    rate = int(round(engine.sample_rate * voice.shift / 50.0)) * 50  # a round rate: short filters
    return resample(audio, rate, SAMPLE_RATE)


def _key(voice: Voice, text: str, seed: int) -> str | None:
    if voice.engine == "piper":
        engine = get_engine()
        return content_key(
            engine="piper",
            model=engine.model_path.name,
            size=engine.model_path.stat().st_size,
            params=vars(voice.piper),
            shift=voice.shift,
            text=text,
            seed=seed,
        )
    if voice.engine == "espeak":  # deterministic: the seed plays no part
        return content_key(engine="espeak", params=vars(voice.espeak), text=text)
    if voice.engine == "command" and voice.spec is not None:
        return content_key(engine="command", spec=voice.spec, text=text, seed=seed)
    return None


def synthesize(
    text: str, voice: str | Voice, seed: int = 0, *, use_cache: bool = True
) -> np.ndarray:
    """Speaks ``text`` cleanly; returns (N,) float32 at 16 kHz with peak ``LEVEL``.

    Args:
        text: what to say.
        voice: a voice name or :class:`Voice`.
        seed: drives Piper's sampling noise (espeak-ng and recordings ignore it).
        use_cache: read and write the on-disk cache (False always synthesizes, for timing).
    """
    v = get_voice(voice) if isinstance(voice, str) else voice
    text = " ".join(text.split())
    if not text:
        raise ConfigError("text to speak is empty")

    def make() -> np.ndarray:
        if v.engine == "piper":
            audio = _piper_16k(v, text, seed)
        elif v.engine == "espeak":
            assert v.espeak is not None
            audio = resample(
                tts_espeak.synthesize(text, v.espeak), tts_espeak.SAMPLE_RATE, SAMPLE_RATE
            )
        elif v.synth is not None:
            from s2g_bench.speech.audio import prepare

            samples, rate = v.synth(text, seed)
            audio = prepare(samples, rate)
        else:
            raise ConfigError(f"voice {v.name!r} has no way to synthesize (engine {v.engine!r})")
        return (audio * (LEVEL / float(np.max(np.abs(audio))))).astype(np.float32)

    key = _key(v, text, seed) if use_cache else None
    return make() if key is None else _cache().get_or_make(key, make)
