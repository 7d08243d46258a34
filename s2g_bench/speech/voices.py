"""Voices by name and clean synthesis at 16 kHz.

The voices themselves (the ``training``, ``unseen`` and ``user`` sets) are
:mod:`s2g_bench.speech.voice_bank`'s; every lookup here first registers the user voices that
``$S2G_USER_VOICES`` lists (:func:`~s2g_bench.speech.user_voices.load_env_voices`), so a voice
named there works anywhere a built-in one does.

Every voice gives 16 kHz mono float32 peak-normalised to ``LEVEL``; Piper and espeak-ng output
is cached on disk by content hash, and a derived voice's pitch shift is a polyphase resampling.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from s2g_bench.errors import ConfigError, UnknownObjectError
from s2g_bench.speech import tts_espeak, user_voices
from s2g_bench.speech.audio import SAMPLE_RATE, resample
from s2g_bench.speech.cache import ArrayCache, content_key
from s2g_bench.speech.tts_piper import PiperParams, get_engine
from s2g_bench.speech.voice_bank import VOICE_SETS, Voice, registered_voices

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
    """Names of the registered voices, in registration order, optionally of one set.

    Raises:
        ConfigError: ``split`` is None or ``"user"`` and ``$S2G_USER_VOICES`` names a file
            that cannot be read.
    """
    user_voices.load_env_voices()
    broken = user_voices.env_voices_error()
    if broken is not None and split in (None, "user"):
        raise broken
    return tuple(v.name for v in registered_voices().values() if split is None or v.split == split)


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
