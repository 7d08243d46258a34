"""Checking and converting audio before it reaches a model.

Every model in :mod:`s2g_bench.speech` takes 16 kHz mono float32 in [-1, 1]. :func:`prepare`
turns whatever a user hands in into that, or raises :class:`~s2g_bench.errors.AudioError`
with a message that names the problem. The documented conversions:

=====================  =================================================================
input                  result
=====================  =================================================================
empty                  ``AudioError`` ("empty")
NaN or inf anywhere    ``AudioError`` ("non-finite")
all zeros / silent     ``AudioError`` ("silent"): peak below ``SILENCE_PEAK`` (-80 dBFS)
shorter than 0.1 s     ``AudioError`` ("too short")
longer than 30 s       ``AudioError`` ("too long"): Whisper's window; commands last 1-5 s
integer samples        scaled by the dtype's full scale (int16 / 32768, uint8 centred)
float peak above 1     divided by its peak (the shape is kept), with an ``AudioWarning``
clipped (saturated)    kept as is, with an ``AudioWarning`` (ASR still copes)
stereo / multichannel  mixed down to mono by the channel mean; (N, C) or (C, N) with C <= 8
other sample rate      resampled to 16 kHz with a polyphase filter (Kaiser window)
=====================  =================================================================
"""

from __future__ import annotations

import warnings
from fractions import Fraction
from pathlib import Path

import numpy as np
from scipy.signal import resample_poly

from s2g_bench.errors import AudioError

SAMPLE_RATE = 16_000  # Hz, what Whisper and pocketsphinx models expect
MAX_SECONDS = 30.0  # Whisper's window
MIN_SECONDS = 0.1
SILENCE_PEAK = 1e-4  # -80 dBFS
MAX_CHANNELS = 8


class AudioWarning(UserWarning):
    """A documented conversion changed the audio (over-range peak, clipping)."""


def resample(x: np.ndarray, rate_in: int, rate_out: int = SAMPLE_RATE) -> np.ndarray:
    """Resamples a 1-D signal with a polyphase FIR (scipy ``resample_poly``, Kaiser beta 5).

    Args:
        x: (N,) samples.
        rate_in: its sample rate in Hz.
        rate_out: the wanted rate in Hz.

    Returns:
        (M,) float32 samples at ``rate_out``, M = ceil(N * rate_out / rate_in).
    """
    if rate_in <= 0 or rate_out <= 0:
        raise AudioError(f"sample rates must be positive, got {rate_in} -> {rate_out}")
    if rate_in == rate_out:
        return np.asarray(x, dtype=np.float32)
    ratio = Fraction(int(rate_out), int(rate_in))
    y = resample_poly(np.asarray(x, dtype=np.float64), ratio.numerator, ratio.denominator)
    return y.astype(np.float32)


def to_int16(x: np.ndarray) -> np.ndarray:
    """Float [-1, 1] to int16 with rounding (truncation biases quiet speech toward zero)."""
    return np.clip(np.rint(np.asarray(x, dtype=np.float64) * 32767.0), -32768, 32767).astype(
        np.int16
    )


def _to_float(x: np.ndarray) -> np.ndarray:
    if x.dtype == np.uint8:
        return (x.astype(np.float32) - 128.0) / 128.0
    if np.issubdtype(x.dtype, np.integer):
        return (x.astype(np.float64) / float(-np.iinfo(x.dtype).min)).astype(np.float32)
    if np.issubdtype(x.dtype, np.floating) or x.dtype == np.bool_:
        return x.astype(np.float32)
    raise AudioError(f"audio must hold numbers, got dtype {x.dtype}")


def _to_mono(x: np.ndarray) -> np.ndarray:
    if x.ndim == 1:
        return x
    if x.ndim != 2:
        raise AudioError(f"audio must be 1-D (N,) or 2-D (N, C); got shape {x.shape}")
    if x.shape[1] <= MAX_CHANNELS and x.shape[0] > x.shape[1]:
        return x.mean(axis=1)  # (N, C), soundfile's layout
    if x.shape[0] <= MAX_CHANNELS and x.shape[1] > x.shape[0]:
        return x.mean(axis=0)  # (C, N), torchaudio's layout
    raise AudioError(f"cannot tell channels from samples in shape {x.shape} (at most 8 channels)")


def prepare(
    x: np.ndarray,
    sample_rate: int = SAMPLE_RATE,
    *,
    max_seconds: float = MAX_SECONDS,
) -> np.ndarray:
    """Validates audio and converts it to 16 kHz mono float32 in [-1, 1] (see module table).

    Args:
        x: samples, (N,) or (N, C) or (C, N), float or integer.
        sample_rate: the rate of ``x`` in Hz.
        max_seconds: longest accepted duration.

    Returns:
        (M,) float32 at 16 kHz.

    Raises:
        AudioError: for empty, non-finite, silent, too short or too long audio, or a bad rate.
    """
    x = np.asarray(x)
    if x.size == 0:
        raise AudioError("audio is empty (0 samples)")
    if not isinstance(sample_rate, int | np.integer) or not 4_000 <= sample_rate <= 384_000:
        raise AudioError(f"sample rate must be an integer in 4000..384000 Hz, got {sample_rate!r}")
    x = _to_mono(_to_float(x))
    if not np.all(np.isfinite(x)):
        raise AudioError(
            f"audio holds non-finite samples (NaN or inf): {int(np.sum(~np.isfinite(x)))}"
        )
    seconds = x.shape[0] / sample_rate
    if seconds > max_seconds:
        raise AudioError(f"audio is too long: {seconds:.1f} s > {max_seconds:.1f} s")
    if seconds < MIN_SECONDS:
        raise AudioError(
            f"audio is too short: {seconds * 1000:.0f} ms < {MIN_SECONDS * 1000:.0f} ms"
        )
    peak = float(np.max(np.abs(x)))
    if peak < SILENCE_PEAK:
        raise AudioError(f"audio is silent (peak {peak:.2e} below {SILENCE_PEAK:.0e})")
    if peak > 1.0:
        warnings.warn(f"audio peak {peak:.3g} > 1; divided by its peak", AudioWarning, stacklevel=2)
        x = x / peak
    elif np.mean(np.abs(x) >= 0.999 * peak) > 0.002 and peak > 0.5:
        warnings.warn(
            "audio looks clipped (saturated samples); kept as is", AudioWarning, stacklevel=2
        )
    x = resample(x, int(sample_rate), SAMPLE_RATE)
    return np.clip(x, -1.0, 1.0).astype(np.float32)


def load_wav(path: str | Path, *, max_seconds: float = MAX_SECONDS) -> np.ndarray:
    """Reads an audio file with soundfile and :func:`prepare` s it (16 kHz mono float32)."""
    import soundfile as sf

    try:
        data, rate = sf.read(str(path), dtype="float32", always_2d=False)
    except (RuntimeError, OSError, sf.LibsndfileError) as exc:
        raise AudioError(f"cannot read audio file {path}: {exc}") from exc
    return prepare(data, int(rate), max_seconds=max_seconds)


# The file types save_wav writes, by suffix: (soundfile format, subtype).
FORMATS = {".wav": ("WAV", "PCM_16"), ".flac": ("FLAC", "PCM_16"), ".ogg": ("OGG", "VORBIS")}


def save_wav(path: str | Path, x: np.ndarray, sample_rate: int = SAMPLE_RATE) -> None:
    """Writes 16-bit PCM WAV or FLAC, or Ogg Vorbis, by the suffix (PCM rounded, as
    :func:`to_int16`).

    Raises:
        AudioError: for a suffix other than ``.wav``, ``.flac`` or ``.ogg``.
    """
    import soundfile as sf

    fmt = FORMATS.get(Path(path).suffix.lower())
    if fmt is None:
        raise AudioError(f"audio files end in {', '.join(FORMATS)}, got {str(path)!r}")
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    data = to_int16(x) if fmt[1] == "PCM_16" else np.clip(np.asarray(x, np.float32), -1, 1)
    sf.write(str(path), data, sample_rate, format=fmt[0], subtype=fmt[1])
