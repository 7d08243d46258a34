"""Voices by name and clean synthesis at 16 kHz.

The voices themselves (the ``training``, ``diverse``, ``near``, ``far`` and ``user`` sets, and
the ``unseen`` selection, ``near`` + ``far``) are :mod:`s2g_bench.speech.voice_bank`'s; every
lookup here first registers the user voices that ``$S2G_USER_VOICES`` lists
(:func:`~s2g_bench.speech.user_voices.load_env_voices`), so a voice named there works anywhere a
built-in one does.

Every voice gives 16 kHz mono float32 peak-normalised to ``LEVEL``; every built-in engine's
output is cached on disk by content hash (with the engine's package version in the key), and a
derived voice's pitch shift is a polyphase resampling.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from s2g_bench.errors import ConfigError, UnknownObjectError
from s2g_bench.speech import tts_espeak, tts_kokoro, tts_mbrola, tts_pico, user_voices
from s2g_bench.speech.audio import SAMPLE_RATE, resample
from s2g_bench.speech.cache import ArrayCache, content_key
from s2g_bench.speech.tts_kokoro import HibariParams, KokoroParams
from s2g_bench.speech.tts_mbrola import MbrolaParams
from s2g_bench.speech.tts_pico import PicoParams
from s2g_bench.speech.tts_piper import PiperParams, get_engine
from s2g_bench.speech.voice_bank import (
    SELECTIONS,
    VOICE_SETS,
    Voice,
    registered_voices,
    voice_tier,
)

LEVEL = 0.9  # peak of every clean utterance


def get_voice(name: str) -> Voice:
    """Looks a voice up by name; raises :class:`UnknownObjectError` with the known names (or
    :class:`ConfigError` when the name is not built in and ``$S2G_USER_VOICES`` cannot be
    read)."""
    user_voices.load_env_voices()
    voices = registered_voices()
    try:
        return voices[name]
    except KeyError:
        broken = user_voices.env_voices_error()
        if broken is not None:  # it may have been one of the file's voices
            raise ConfigError(f"voice {name!r} is not built in, and {broken}") from None
        raise UnknownObjectError(
            f"unknown voice {name!r}; known: {', '.join(sorted(voices))}"
        ) from None


def list_voices(split: str | None = None) -> tuple[str, ...]:
    """Names of the registered voices, in registration order, optionally of one set (or of the
    ``unseen`` selection, ``near`` + ``far``).

    Raises:
        ConfigError: ``split`` is None or ``"user"`` and ``$S2G_USER_VOICES`` names a file
            that cannot be read.
    """
    user_voices.load_env_voices()
    broken = user_voices.env_voices_error()
    if broken is not None and split in (None, "user"):
        raise broken
    sets = SELECTIONS.get(split, (split,)) if split is not None else None
    return tuple(v.name for v in registered_voices().values() if sets is None or v.split in sets)


def _expand(name: str) -> tuple[str, ...]:
    if name == "all":
        return list_voices()
    if name in VOICE_SETS or name in SELECTIONS:
        return list_voices(name)
    return (get_voice(name).name,)


def resolve_voices(selection: str | Sequence[str]) -> tuple[str, ...]:
    """Turns a voice selection into voice names.

    Args:
        selection: a set (``"training"``, ``"diverse"``, ``"near"``, ``"far"``, ``"user"``),
            ``"unseen"`` (near + far), ``"all"`` (every registered voice), one voice name, or a
            list of names and sets (``["training", "diverse"]``), in order, without repeats.

    Raises:
        UnknownObjectError: for a name that is not registered.
        ConfigError: for an empty selection.
    """
    items = [selection] if isinstance(selection, str) else [str(n) for n in selection]
    names = tuple(n for item in items for n in _expand(item))
    if not names:
        raise ConfigError(f"voice selection {selection!r} holds no voice")
    return tuple(dict.fromkeys(names))


def tier_of(name: str, trained_on: Sequence[str] = ("joe",)) -> str:
    """``"training"``, ``"near"`` or ``"far"``: voice ``name`` for a student trained on the
    voices ``trained_on`` (see :func:`~s2g_bench.speech.voice_bank.voice_tier`)."""
    return voice_tier(get_voice(name), [get_voice(t) for t in resolve_voices(trained_on)])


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
    if voice.params is not None:  # Pico, Kokoro, hibari, MBROLA
        p = voice.params
        seeded = isinstance(p, HibariParams)  # the others ignore the seed
        return content_key(
            engine=voice.engine,
            version=_engine_version(voice),
            params=vars(p),
            text=text,
            **({"seed": seed} if seeded else {}),
        )
    if voice.engine == "command" and voice.spec is not None:
        return content_key(engine="command", spec=voice.spec, text=text, seed=seed)
    return None


def _engine_version(voice: Voice) -> str:
    p = voice.params
    if isinstance(p, PicoParams):
        return tts_pico.engine_version()
    if isinstance(p, MbrolaParams):
        size = tts_mbrola.voice_file(p.voice).stat().st_size
        return f"{tts_mbrola.engine_version()} {p.voice} {size}"
    return tts_kokoro.engine_version(voice.engine)


def _engine_16k(voice: Voice, text: str, seed: int) -> np.ndarray:
    p = voice.params
    if isinstance(p, PicoParams):
        return tts_pico.synthesize(text, p)
    if isinstance(p, KokoroParams):
        return resample(tts_kokoro.synthesize_kokoro(text, p), tts_kokoro.SAMPLE_RATE, SAMPLE_RATE)
    if isinstance(p, HibariParams):
        audio = tts_kokoro.synthesize_hibari(text, p, seed)
        return resample(audio, tts_kokoro.SAMPLE_RATE, SAMPLE_RATE)
    assert isinstance(p, MbrolaParams)
    audio, rate = tts_mbrola.synthesize(text, p)
    return resample(audio, rate, SAMPLE_RATE)


def synthesize(
    text: str, voice: str | Voice, seed: int = 0, *, use_cache: bool = True
) -> np.ndarray:
    """Speaks ``text`` cleanly; returns (N,) float32 at 16 kHz with peak ``LEVEL``.

    Args:
        text: what to say.
        voice: a voice name or :class:`Voice`.
        seed: drives Piper's and hibari's sampling noise (the other engines and recordings
            ignore it).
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
        elif v.params is not None:
            audio = _engine_16k(v, text, seed)
        elif v.synth is not None:
            from s2g_bench.speech.audio import prepare

            samples, rate = v.synth(text, seed)
            audio = prepare(samples, rate)
        else:
            raise ConfigError(f"voice {v.name!r} has no way to synthesize (engine {v.engine!r})")
        return (audio * (LEVEL / float(np.max(np.abs(audio))))).astype(np.float32)

    key = _key(v, text, seed) if use_cache else None
    return make() if key is None else _cache().get_or_make(key, make)
