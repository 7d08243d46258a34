"""SVOX Pico synthesis, from the PyPI package ``py-nanotts`` (Apache-2.0).

Pico is an HMM-based parametric synthesiser (the one in older Android phones), a different
engine from Piper's neural VITS and espeak-ng's formant synthesis. The package ships the
lingware of two English voices, both female: ``en-US`` (lh0) and ``en-GB`` (kh0); speed and
pitch are Pico's own prosody multipliers. Output is 16 kHz 16-bit PCM, deterministic: the same
text and settings give the same samples in any call or process (no randomness, no state).
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import metadata

import numpy as np

from s2g_bench.errors import AssetError, AudioError, ConfigError

SAMPLE_RATE = 16_000  # Pico's fixed output rate
LANGUAGES = ("en-US", "en-GB")


@dataclass(frozen=True)
class PicoParams:
    """A Pico voice: its lingware and prosody multipliers."""

    language: str = "en-US"  # "en-US" or "en-GB"
    speed: float = 1.0  # > 1 is faster (Pico clamps to 0.2..5)
    pitch: float = 1.0  # > 1 is higher (Pico clamps to 0.5..2)

    def __post_init__(self) -> None:
        if self.language not in LANGUAGES:
            raise ConfigError(f"Pico language must be one of {LANGUAGES}, got {self.language!r}")
        if not 0.5 <= self.speed <= 2.0 or not 0.5 <= self.pitch <= 2.0:
            raise ConfigError(
                f"Pico speed and pitch must be in [0.5, 2], got {self.speed}, {self.pitch}"
            )


def engine_version() -> str:
    """The installed ``py-nanotts`` version (part of the cache key)."""
    try:
        return metadata.version("py-nanotts")
    except metadata.PackageNotFoundError as exc:
        raise AssetError(
            "Pico voices need the package py-nanotts (pip install -e . installs it)"
        ) from exc


def synthesize(text: str, params: PicoParams) -> np.ndarray:
    """Speaks ``text``; returns (N,) float32 at 16 kHz, peak-normalised to 1.

    Raises:
        AssetError: ``py-nanotts`` is missing.
        AudioError: nothing was spoken.
    """
    engine_version()
    from py_nanotts import NanoTTS

    speed = None if params.speed == 1.0 else params.speed
    pitch = None if params.pitch == 1.0 else params.pitch
    pcm = NanoTTS().speak(text, voice=params.language, speed=speed, pitch=pitch)
    audio = np.frombuffer(pcm, dtype="<i2").astype(np.float32) / 32768.0
    peak = float(np.max(np.abs(audio))) if audio.size else 0.0
    if peak < 1e-4:
        raise AudioError(f"Pico produced silence for {text!r} ({params.language})")
    return (audio / peak).astype(np.float32)
