"""Speaker augmentation: each transform does what it says, checked against independent
measures (duration, pitch by autocorrelation, spectral centroid), and repeats bit for bit."""

import numpy as np
import pytest

from s2g_bench.errors import ConfigError
from s2g_bench.speech import speaker_augment as sa

RATE = 16_000


def _voiced(f0: float = 120.0, seconds: float = 1.5, formant: float = 700.0) -> np.ndarray:
    """A pulse train at ``f0`` through one resonance at ``formant``: a crude vowel."""
    from scipy import signal

    n = int(seconds * RATE)
    pulses = np.zeros(n)
    pulses[:: int(RATE / f0)] = 1.0
    r, w = 0.97, 2 * np.pi * formant / RATE
    vowel = signal.lfilter([1.0], [1.0, -2 * r * np.cos(w), r * r], pulses)
    return (0.5 * vowel / np.max(np.abs(vowel))).astype(np.float32)


def _pitch(x: np.ndarray) -> float:
    seg = x[len(x) // 4 : len(x) // 4 + 4096] - np.mean(x)
    ac = np.correlate(seg, seg, "full")[len(seg) - 1 :]
    lo, hi = RATE // 400, RATE // 60
    return RATE / (lo + int(np.argmax(ac[lo:hi])))


def _centroid(x: np.ndarray) -> float:
    mag = np.abs(np.fft.rfft(x))
    f = np.fft.rfftfreq(len(x), 1 / RATE)
    return float((f * mag).sum() / mag.sum())


def test_tempo_changes_duration_not_pitch():
    x = _voiced()
    for factor in (0.85, 1.15):
        y = sa.tempo(x, factor)
        assert len(y) == pytest.approx(len(x) / factor, abs=2)
        assert _pitch(y) == pytest.approx(_pitch(x), rel=0.04)


def test_pitch_changes_pitch_not_duration():
    x = _voiced()
    for semitones in (-3.0, 3.0):
        y = sa.pitch(x, semitones)
        assert len(y) == len(x)
        assert _pitch(y) / _pitch(x) == pytest.approx(2 ** (semitones / 12), rel=0.04)


def test_formant_and_vtlp_move_the_spectrum_and_formant_keeps_pitch():
    x = _voiced(formant=900.0)
    up, down = sa.formant(x, 1.12), sa.formant(x, 0.88)
    assert _centroid(up) > _centroid(x) > _centroid(down)
    assert _pitch(up) == pytest.approx(_pitch(x), rel=0.03)
    assert _centroid(sa.vtlp(x, 1.1)) > _centroid(x) > _centroid(sa.vtlp(x, 0.9))


def test_tilt_microphone_codec():
    x = _voiced(formant=1500.0)
    assert _centroid(sa.tilt(x, 3.0)) > _centroid(x) > _centroid(sa.tilt(x, -3.0))
    mic = sa.microphone(x, 3)
    np.testing.assert_array_equal(mic, sa.microphone(x, 3))
    assert not np.array_equal(mic, sa.microphone(x, 4))
    phone = sa.codec(x, "telephone")
    spectrum = np.abs(np.fft.rfft(phone))
    f = np.fft.rfftfreq(len(phone), 1 / RATE)
    assert spectrum[f > 4200].sum() < 0.01 * spectrum.sum()  # nothing above the 8 kHz Nyquist
    with pytest.raises(ConfigError, match="codec"):
        sa.codec(x, "mp3")


def test_chains_are_seeded_normalised_and_varied():
    x = _voiced()
    a, b = sa.augment_speaker(x, 5), sa.augment_speaker(x, 5)
    np.testing.assert_array_equal(a, b)
    chains = [sa.draw_chain(np.random.default_rng(s)) for s in range(200)]
    used = {name for chain in chains for name, _ in chain}
    assert used == set(sa.RANGES)
    for chain in chains[:20]:
        y = sa.apply_chain(x, chain)
        assert np.isfinite(y).all() and abs(float(np.max(np.abs(y))) - sa.LEVEL) < 1e-5
    with pytest.raises(ConfigError, match="unknown speaker transform"):
        sa.apply_chain(x, [("reverse", 1.0)])
