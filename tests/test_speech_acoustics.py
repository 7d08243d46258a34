"""Acoustics: y = x * h + alpha * n with the SNR measured over the speech; seeded conditions."""

import numpy as np
import pytest

from s2g_bench.errors import UnknownObjectError
from s2g_bench.speech import acoustics, noise, voices
from s2g_bench.speech.acoustics import (
    CONDITIONS,
    Augmenter,
    Condition,
    apply,
    apply_seeded,
    snr_db,
    speech_power,
)
from s2g_bench.speech.rooms import RoomSpec, simulate

RATE = 16_000


@pytest.fixture(scope="module")
def clean() -> np.ndarray:
    return voices.synthesize("pick up the teddy bear by its head", "joe", seed=0)


def test_conditions_are_named_and_clean_is_identity(clean):
    assert set(CONDITIONS) == {"clean", "stationary", "reverberant", "babble", "point_source"}
    assert all(c.snr_db == 8.0 for c in CONDITIONS.values())
    assert np.array_equal(apply_seeded(clean, "clean", 0), clean)
    with pytest.raises(UnknownObjectError, match="known"):
        apply_seeded(clean, "underwater", 0)


def test_snr_counts_speech_not_silence():
    rng = np.random.default_rng(0)
    speech = np.concatenate([np.zeros(RATE), rng.standard_normal(RATE), np.zeros(RATE)])
    n = rng.standard_normal(3 * RATE)
    assert abs(speech_power(speech) - 1.0) < 0.05  # the silences are not averaged in
    assert abs(snr_db(speech, n) - 0.0) < 0.2
    whole_clip = 10 * np.log10(np.mean(speech**2) / np.mean(n**2))
    assert whole_clip < -4.5  # what counting the silences would have said


@pytest.mark.parametrize("name", ["stationary", "babble", "point_source"])
def test_noise_is_scaled_to_the_target_snr(clean, name):
    """Rebuilds the mixture's parts with the same draws and checks the SNR independently."""
    c = CONDITIONS[name]
    y = apply(clean, c, np.random.default_rng(4))
    dry = apply(clean, Condition(name, "", c.room, None), np.random.default_rng(4))  # room only
    assert y.dtype == np.float32 and abs(np.max(np.abs(y)) - acoustics.PEAK) < 1e-6
    rng = np.random.default_rng(4)
    room = acoustics.room_bank(name).room(int(rng.integers(1 << 30)))
    lead = int(rng.uniform(0.1, 0.4) * RATE)
    reverberant = np.convolve(clean, room.talker)[: len(clean) + int(acoustics.TAIL_SECONDS * RATE)]
    assert len(y) == lead + len(reverberant) and len(dry) == len(reverberant)
    speech = np.concatenate([np.zeros(lead), reverberant])
    scale = np.dot(y, speech) / np.dot(speech, speech)  # y = scale * (speech + alpha n)
    residual = y / scale - speech
    assert abs(snr_db(speech, residual) - 8.0) < 0.5


def test_room_simulation_matches_its_target():
    import pyroomacoustics as pra

    spec = RoomSpec((4.0, 3.5, 2.5), (4.5, 4.0, 2.8), (0.4, 0.45), (1.0, 1.2))
    room = simulate(spec, seed=3)
    assert room.rirs.shape[0] == 4 and room.rirs.dtype == np.float32
    measured = pra.experimental.measure_rt60(room.talker, fs=RATE)
    assert 0.6 * room.rt60_target < measured < 1.6 * room.rt60_target
    assert np.array_equal(simulate(spec, seed=3).rirs, room.rirs)


def test_conditions_are_seeded_and_differ(clean):
    for name in ("stationary", "reverberant", "babble", "point_source"):
        a, b = apply_seeded(clean, name, 1), apply_seeded(clean, name, 1)
        assert np.array_equal(a, b), name
        assert not np.array_equal(a[:1000], apply_seeded(clean, name, 2)[:1000]), name
        assert np.all(np.isfinite(a)) and len(a) > len(clean)


def test_noise_kinds_have_unit_rms_and_their_character():
    rng = np.random.default_rng(0)
    x = noise.stationary(rng, RATE, hum=False)
    spectrum = np.abs(np.fft.rfft(x)) ** 2
    assert (
        abs(np.std(x) - 1) < 1e-3 and spectrum[50:500].mean() > spectrum[5000:7000].mean()
    )  # coloured
    for kind in (noise.music, noise.television, noise.talker):
        y = kind(rng, RATE)
        assert y.shape == (RATE,) and np.all(np.isfinite(y))
    assert len(noise.babble_clips()) == len(noise.BABBLE_SENTENCES)


def test_augmenter_is_on_the_fly_from_the_train_bank(clean):
    aug = Augmenter(seed=0, p_clean=0.0, conditions=("stationary",))
    a, b = aug(clean), aug(clean)
    assert not np.array_equal(a[:2000], b[:2000])  # a new draw each call
    assert Augmenter(seed=0, p_clean=1.0)(clean).tolist() == clean.tolist()
    assert (
        acoustics.room_bank("stationary", "train").size
        > acoustics.room_bank("stationary", "eval").size
    )
