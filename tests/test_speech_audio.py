"""Bad audio gives the documented error or conversion; resampling and the cache are correct."""

import warnings

import numpy as np
import pytest

from s2g_bench.errors import AudioError
from s2g_bench.seeding import stable_seed
from s2g_bench.speech.audio import AudioWarning, load_wav, prepare, resample, save_wav, to_int16
from s2g_bench.speech.cache import ArrayCache, content_key

RATE = 16_000


def tone(seconds=1.0, rate=RATE, freq=440.0, amp=0.5):
    t = np.arange(int(seconds * rate)) / rate
    return (amp * np.sin(2 * np.pi * freq * t)).astype(np.float32)


@pytest.mark.parametrize(
    ("audio", "rate", "message"),
    [
        (np.zeros(0, np.float32), RATE, "empty"),
        (np.zeros(RATE, np.float32), RATE, "silent"),
        (np.where(np.arange(RATE) == 5, np.nan, 0.1).astype(np.float32), RATE, "non-finite"),
        (np.where(np.arange(RATE) == 5, np.inf, 0.1).astype(np.float32), RATE, "non-finite"),
        (tone(31.0), RATE, "too long"),
        (tone(0.05), RATE, "too short"),
        (tone(1.0), 0, "sample rate"),
        (tone(1.0), 16000.5, "sample rate"),
        (np.ones((3, 3, 3), np.float32), RATE, "1-D"),
        (np.array(["a", "b"] * 2000), RATE, "numbers"),
    ],
)
def test_bad_audio_raises_a_clear_error(audio, rate, message):
    with pytest.raises(AudioError, match=message):
        prepare(audio, rate)


def test_documented_conversions():
    x = tone(1.0)
    stereo = np.stack([x, x], axis=1)  # (N, 2)
    np.testing.assert_allclose(prepare(stereo), x, atol=1e-6)
    np.testing.assert_allclose(prepare(stereo.T), x, atol=1e-6)  # (2, N)
    np.testing.assert_allclose(prepare(to_int16(x)), x, atol=1e-4)  # int16 scaled
    with pytest.warns(AudioWarning, match="peak"):
        y = prepare(4.0 * x)  # over-range float: divided by its peak
    assert np.max(np.abs(y)) <= 1.0 and np.corrcoef(x, y)[0, 1] > 0.999
    with pytest.warns(AudioWarning, match="clipped"):
        prepare(np.clip(3.0 * x, -1.0, 1.0))  # saturated: kept, with a warning
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        prepare(x)  # a clean tone gives no warning
    y = prepare(tone(1.0, rate=44_100), 44_100)  # other rate: resampled
    assert len(y) == RATE and y.dtype == np.float32


def test_resampling_keeps_frequency_and_level():
    x = tone(1.0, rate=22_050, freq=1000.0)
    y = resample(x, 22_050, RATE)
    spectrum = np.abs(np.fft.rfft(y * np.hanning(len(y))))
    assert abs(np.argmax(spectrum) * RATE / len(y) - 1000.0) < 2.0
    assert abs(np.std(y[200:-200]) - np.std(x)) < 0.01
    alias = resample(tone(1.0, rate=22_050, freq=10_000.0), 22_050, RATE)  # above 8 kHz Nyquist
    assert np.std(alias[500:-500]) < 0.01  # filtered out, not folded back


def test_int16_rounds_and_wav_round_trips(tmp_path):
    assert to_int16(np.array([0.4 / 32767, 0.6 / 32767, -0.6 / 32767, 2.0]))[:4].tolist() == [
        0,
        1,
        -1,
        32767,
    ]
    x = tone(0.5)
    save_wav(tmp_path / "a.wav", x)
    np.testing.assert_allclose(load_wav(tmp_path / "a.wav"), x, atol=1 / 32767)
    (tmp_path / "bad.wav").write_bytes(b"not audio")
    with pytest.raises(AudioError, match="cannot read"):
        load_wav(tmp_path / "bad.wav")


def test_cache_is_content_addressed_and_survives_corruption(tmp_path):
    cache = ArrayCache("t", root=tmp_path)
    k1, k2 = content_key(a=1, b="x"), content_key(b="x", a=1)
    assert k1 == k2 and k1 != content_key(a=2, b="x")
    assert stable_seed("a", 1) == stable_seed("a", 1) != stable_seed("a", 2)
    calls = []
    make = lambda: calls.append(1) or np.arange(5)  # noqa: E731
    np.testing.assert_array_equal(cache.get_or_make(k1, make), np.arange(5))
    np.testing.assert_array_equal(cache.get_or_make(k1, make), np.arange(5))
    assert len(calls) == 1
    assert not list(cache.folder.rglob(".tmp-*"))  # no temporary left behind
    cache.path(k1).write_bytes(b"garbage")
    with pytest.warns(UserWarning, match="sha256"):
        assert cache.get(k1) is None and not cache.path(k1).exists()
