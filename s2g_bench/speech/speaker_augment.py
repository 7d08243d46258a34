"""Speaker augmentation: seeded transforms that make one voice sound like other speakers and
other microphones, as speech researchers augment ASR training data.

Each transform is a pure function of the clip and its parameters (16 kHz float32 in, the same
out; numpy and scipy only, so the same arguments give the same samples bit for bit):

=====================  ====================================================================
``tempo``              speaking rate alone (WSOLA time-stretch: pitch and formants kept)
``pitch``              pitch alone, in semitones: resampled (pitch and formants move), put
                       back to the original length by WSOLA, formants moved back by ``formant``
``formant``            the spectral envelope warped along frequency (cepstral source-filter
                       split, harmonics kept): a longer or shorter vocal tract, same pitch
``vtlp``               vocal-tract-length perturbation (Jaitly and Hinton, 2013): the whole
                       magnitude spectrum warped piecewise-linearly, pitch and formants alike
``tilt``               spectral tilt in dB per octave around 1 kHz (breathy or pressed voice,
                       a distant or close microphone)
``microphone``         a microphone's colouring: a high-pass, a low-pass and up to three
                       peaking bands of +-6 dB
``codec``              a telephone line (300-3400 Hz, 8 kHz, G.711 mu-law) or a narrowband
                       channel (8 kHz)
=====================  ====================================================================

:func:`draw_chain` draws a chain of them from a generator (each transform with its own
probability, parameters in the ranges of :data:`RANGES`), :func:`apply_chain` applies it, and
:func:`augment_speaker` does both from a seed. The result is peak-normalised to ``LEVEL`` (the
clean voices' peak), so a room condition applied afterwards sees the level it expects.
"""

from __future__ import annotations

import numpy as np
from scipy import signal

from s2g_bench.errors import ConfigError
from s2g_bench.speech.audio import SAMPLE_RATE, resample

LEVEL = 0.9
NFFT, HOP = 512, 128  # 32 ms frames, 8 ms hop
LIFTER = 28  # cepstral coefficients of the envelope (below a 400 Hz voice's pitch period)
# (probability, low, high) of each transform in a drawn chain
RANGES: dict[str, tuple[float, float, float]] = {
    "tempo": (0.4, 0.85, 1.15),
    "pitch": (0.5, -3.0, 3.0),  # semitones
    "formant": (0.4, 0.88, 1.12),
    "vtlp": (0.3, 0.9, 1.1),
    "tilt": (0.4, -3.0, 3.0),  # dB per octave
    "microphone": (0.5, 0.0, 1.0),  # the parameter seeds the filters
    "codec": (0.15, 0.0, 1.0),  # < 0.5: telephone, else narrowband
}
Chain = list[tuple[str, float]]


def _stft(x: np.ndarray) -> np.ndarray:
    return signal.stft(x, SAMPLE_RATE, "hann", NFFT, NFFT - HOP, boundary="even")[2]


def _istft(z: np.ndarray, n: int) -> np.ndarray:
    y = signal.istft(z, SAMPLE_RATE, "hann", NFFT, NFFT - HOP, boundary=True)[1]
    out = np.zeros(n, np.float32)
    out[: min(n, len(y))] = y[:n]
    return out


def _warp_bins(mag: np.ndarray, source: np.ndarray) -> np.ndarray:
    """Magnitudes read at fractional bin positions ``source`` (F,) of ``mag`` (F, T)."""
    src = np.clip(source, 0, mag.shape[0] - 1)
    lo = np.floor(src).astype(int)
    hi = np.minimum(lo + 1, mag.shape[0] - 1)
    w = (src - lo)[:, None]
    return (1 - w) * mag[lo] + w * mag[hi]


def wsola(x: np.ndarray, rate: float, frame: int = 512, tolerance: int = 128) -> np.ndarray:
    """``x`` played ``rate`` times faster without a change of pitch (WSOLA)."""
    hop = frame // 2
    win = np.hanning(frame + 2)[1:-1].astype(np.float64)
    pad = np.concatenate([np.zeros(frame + tolerance), x, np.zeros(2 * frame + tolerance)])
    n_out = int(round(len(x) / rate))
    frames = n_out // hop + 1
    out, norm = np.zeros(frames * hop + frame), np.zeros(frames * hop + frame)
    prev = frame + tolerance
    for k in range(frames):
        nominal = frame + tolerance + int(round(k * hop * rate))
        if k == 0:
            pos = nominal
        else:
            target = pad[prev + hop : prev + hop + frame]
            region = pad[nominal - tolerance : nominal + tolerance + frame]
            pos = nominal - tolerance + int(np.argmax(np.correlate(region, target, "valid")))
        out[k * hop : k * hop + frame] += win * pad[pos : pos + frame]
        norm[k * hop : k * hop + frame] += win
        prev = pos
    y = out[frame:] / np.maximum(norm[frame:], 1e-3)  # drop the lead-in of zeros
    return y[:n_out].astype(np.float32)


def tempo(x: np.ndarray, factor: float) -> np.ndarray:
    """Speaking rate times ``factor`` (> 1 faster), pitch and formants kept."""
    return wsola(x, factor)


def formant(x: np.ndarray, alpha: float) -> np.ndarray:
    """Spectral envelope warped by ``alpha`` (> 1 moves formants up: a shorter vocal tract),
    the harmonics (pitch) left where they are."""
    z = _stft(x)
    mag = np.abs(z) + 1e-9
    cep = np.fft.irfft(np.log(mag), axis=0)
    cep[LIFTER:-LIFTER] = 0.0
    env = np.exp(np.fft.rfft(cep, axis=0).real)  # (F, T)
    bins = np.arange(mag.shape[0], dtype=np.float64)
    warped = _warp_bins(env, bins / alpha)
    return _istft(z * (warped / env), len(x))


def vtlp(x: np.ndarray, alpha: float, f_hi: float = 4800.0) -> np.ndarray:
    """The magnitude spectrum warped by ``alpha`` below a boundary, then linearly to Nyquist
    (Jaitly and Hinton's VTLP; ``f_hi`` as theirs at 16 kHz), phases kept."""
    z = _stft(x)
    nyq = SAMPLE_RATE / 2
    f = np.linspace(0.0, nyq, z.shape[0])
    edge = f_hi * min(alpha, 1.0) / alpha
    # the inverse warp: which input frequency lands on each output frequency
    upper = edge + (f - alpha * edge) * (nyq - edge) / (nyq - alpha * edge)
    src = np.where(f <= alpha * edge, f / alpha, upper)
    mag = _warp_bins(np.abs(z), src / (nyq / (z.shape[0] - 1)))
    return _istft(mag * np.exp(1j * np.angle(z)), len(x))


def pitch(x: np.ndarray, semitones: float) -> np.ndarray:
    """Pitch moved by ``semitones``, length and formants kept (resampled, WSOLA, formant)."""
    r = 2.0 ** (semitones / 12.0)
    rate = int(round(SAMPLE_RATE * r / 50.0)) * 50  # a round rate: short polyphase filters
    r = rate / SAMPLE_RATE
    y = wsola(resample(x, rate, SAMPLE_RATE), 1.0 / r)[: len(x)]
    return formant(y, 1.0 / r)


def tilt(x: np.ndarray, db_per_octave: float) -> np.ndarray:
    """A zero-phase gain of ``db_per_octave`` per octave around 1 kHz (flat below 100 Hz)."""
    spec = np.fft.rfft(x)
    f = np.maximum(np.fft.rfftfreq(len(x), 1.0 / SAMPLE_RATE), 100.0)
    gain = 10.0 ** (db_per_octave * np.log2(f / 1000.0) / 20.0)
    return np.fft.irfft(spec * gain, len(x)).astype(np.float32)


def _peaking(f0: float, gain_db: float, q: float) -> np.ndarray:
    """An RBJ peaking biquad as one second-order section."""
    a, w = 10.0 ** (gain_db / 40.0), 2 * np.pi * f0 / SAMPLE_RATE
    alpha = np.sin(w) / (2 * q)
    b = [1 + alpha * a, -2 * np.cos(w), 1 - alpha * a]
    den = [1 + alpha / a, -2 * np.cos(w), 1 - alpha / a]
    return np.asarray([[*(np.asarray(b) / den[0]), 1.0, den[1] / den[0], den[2] / den[0]]])


def microphone(x: np.ndarray, seed: int) -> np.ndarray:
    """A microphone drawn from ``seed``: high-pass 60-250 Hz, low-pass 4-7.6 kHz, 1-3 bands."""
    rng = np.random.default_rng(seed)
    sos = [
        signal.butter(2, rng.uniform(60, 250), "highpass", fs=SAMPLE_RATE, output="sos"),
        signal.butter(4, rng.uniform(4000, 7600), "lowpass", fs=SAMPLE_RATE, output="sos"),
    ]
    for _ in range(int(rng.integers(1, 4))):
        sos.append(_peaking(rng.uniform(300, 4000), rng.uniform(-6, 6), rng.uniform(0.7, 2.0)))
    return signal.sosfilt(np.concatenate(sos), x).astype(np.float32)


def codec(x: np.ndarray, kind: str) -> np.ndarray:
    """``"telephone"`` (300-3400 Hz, 8 kHz, 8-bit mu-law) or ``"narrowband"`` (8 kHz)."""
    if kind not in ("telephone", "narrowband"):
        raise ConfigError(f"codec must be 'telephone' or 'narrowband', got {kind!r}")
    y = x
    if kind == "telephone":
        band = signal.butter(4, [300, 3400], "bandpass", fs=SAMPLE_RATE, output="sos")
        y = signal.sosfilt(band, y)
    y = resample(np.asarray(y, np.float32), SAMPLE_RATE, 8000)
    if kind == "telephone":
        mu = 255.0
        y = y / max(float(np.max(np.abs(y))), 1e-9)
        code = np.round(np.sign(y) * np.log1p(mu * np.abs(y)) / np.log1p(mu) * 127)
        y = np.sign(code) * np.expm1(np.abs(code) / 127 * np.log1p(mu)) / mu
    return resample(np.asarray(y, np.float32), 8000, SAMPLE_RATE)[: len(x)]


def draw_chain(rng: np.random.Generator) -> Chain:
    """The transforms and parameters of one augmentation, in the order they apply."""
    chain = []
    for name, (p, low, high) in RANGES.items():
        hit, value = rng.random() < p, float(rng.uniform(low, high))  # always two draws
        if hit:
            chain.append((name, value))
    return chain


def apply_chain(x: np.ndarray, chain: Chain) -> np.ndarray:
    """``x`` through ``chain``'s transforms, peak-normalised to ``LEVEL``."""
    y = np.asarray(x, np.float32)
    for name, value in chain:
        if name == "microphone":
            y = microphone(y, int(value * 2**31))
        elif name == "codec":
            y = codec(y, "telephone" if value < 0.5 else "narrowband")
        elif name in _BY_NAME:
            y = _BY_NAME[name](y, value)
        else:
            raise ConfigError(f"unknown speaker transform {name!r}; known: {', '.join(RANGES)}")
    peak = float(np.max(np.abs(y))) if y.size else 0.0
    return (y * (LEVEL / peak)).astype(np.float32) if peak > 1e-6 else y


def augment_speaker(x: np.ndarray, seed: int) -> np.ndarray:
    """``x`` as another speaker through another microphone: a chain drawn from ``seed``."""
    return apply_chain(x, draw_chain(np.random.default_rng(seed)))


_BY_NAME = {"tempo": tempo, "pitch": pitch, "formant": formant, "vtlp": vtlp, "tilt": tilt}
