"""MBROLA diphone synthesis, driven by Debian's espeak-ng (``espeak-ng -v mb-us2``).

MBROLA concatenates diphones cut from recordings of one human speaker per voice: a third kind
of engine beside neural (Piper, Kokoro) and formant (espeak-ng) or HMM (Pico) synthesis.
espeak-ng turns the text into phonemes and a pitch contour and pipes them to the ``mbrola``
program. The program (Debian ``mbrola``, contrib, AGPL-3) and the voices (``mbrola-us2``,
``mbrola-us3``, ``mbrola-en1``, non-free) come from apt; ``setup.sh`` adds Debian's
``contrib non-free`` components and installs them. The voices' licences allow use with the
MBROLA program only and forbid selling them or building them into a product that is sold
(``docs/speech.md``): they are evaluation voices here, never training voices, and no audio they
make is shipped.

The Python package's espeak-ng (``espeakng-loader``) has no MBROLA voices, so the system's
``espeak-ng`` runs in a subprocess, the text on its standard input. Its output (16 kHz) is
deterministic: the same text and settings give the same samples in every run.
"""

from __future__ import annotations

import io
import shutil
import subprocess
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from s2g_bench.errors import AssetError, AudioError, ConfigError

VOICE_DIR = Path("/usr/share/mbrola")
VOICES = ("us1", "us2", "us3", "en1")  # us1 is female (too hard for Whisper: not in the bank)


@dataclass(frozen=True)
class MbrolaParams:
    """An MBROLA voice through espeak-ng: the diphone database and espeak-ng's prosody."""

    voice: str = "us2"
    rate: int = 130  # words per minute (espeak-ng's default, 175, is harder to follow)
    pitch: int = 50  # base pitch, 0..100

    def __post_init__(self) -> None:
        if self.voice not in VOICES:
            raise ConfigError(f"MBROLA voice must be one of {VOICES}, got {self.voice!r}")
        if not 80 <= self.rate <= 450 or not 0 <= self.pitch <= 100:
            raise ConfigError(f"MBROLA rate must be 80-450 and pitch 0-100, got {self}")


def _missing(what: str) -> AssetError:
    return AssetError(
        f"MBROLA voices need {what}: run `bash setup.sh --no-run` (it adds Debian's contrib "
        "and non-free components and installs espeak-ng, mbrola, mbrola-us2, mbrola-us3 and "
        "mbrola-en1)"
    )


@lru_cache(maxsize=1)
def engine_version() -> str:
    """espeak-ng's version line (part of the cache key, with the voice file's size)."""
    exe = shutil.which("espeak-ng")
    if exe is None or shutil.which("mbrola") is None:
        raise _missing("the programs espeak-ng and mbrola")
    out = subprocess.run([exe, "--version"], capture_output=True, text=True, check=False)
    return " ".join(out.stdout.split()[:4])


def voice_file(voice: str) -> Path:
    """The diphone database of ``voice`` (raises :class:`AssetError` when not installed)."""
    path = VOICE_DIR / voice / voice
    if not path.is_file():
        raise _missing(f"the Debian package mbrola-{voice}")
    return path


def synthesize(text: str, params: MbrolaParams, timeout: float = 30.0) -> tuple[np.ndarray, int]:
    """Speaks ``text``; returns ((N,) float32 peak-normalised to 1, sample rate).

    Raises:
        AssetError: espeak-ng, mbrola or the voice is not installed.
        AudioError: nothing was spoken.
    """
    import soundfile as sf

    engine_version()
    voice_file(params.voice)
    argv = ["espeak-ng", "-v", f"mb-{params.voice}", "-s", str(params.rate), "-p"]
    argv += [str(params.pitch), "--stdout"]
    proc = subprocess.run(
        argv, input=text.encode(), capture_output=True, timeout=timeout, check=False
    )
    if proc.returncode != 0 or len(proc.stdout) < 100:
        err = proc.stderr.decode(errors="replace")[-300:]
        raise AudioError(f"espeak-ng with MBROLA {params.voice} failed on {text!r}: {err}")
    audio, rate = sf.read(io.BytesIO(proc.stdout), dtype="float32")
    peak = float(np.max(np.abs(audio))) if audio.size else 0.0
    if peak < 1e-4:
        raise AudioError(f"MBROLA {params.voice} produced silence for {text!r}")
    return (audio / peak).astype(np.float32), int(rate)
