"""Room acoustics and noise: y = x * h + alpha * n, in named conditions.

x is the clean command, h a simulated room impulse response (:mod:`~s2g_bench.speech.rooms`),
n a noise (:mod:`~s2g_bench.speech.noise`) and alpha sets the signal-to-noise ratio, measured
over the speech only (frames within 30 dB of the loudest, so silences do not count) against
the noise over the whole clip. The output starts with 0.1-0.4 s of room noise before the
speech, and the reverberant tail is kept up to 0.5 s; its peak is scaled to 0.9.

The four conditions mirror the paper's (its RIRs and noise came from OpenSLR's RIRS_NOISES:
rooms, isotropic noise, point-source noise), all at 8 dB; the rooms and noise were tuned so
that Whisper tiny.en (int8, vocabulary prompt) still understands most of the training voice
(WER on 40 commands of ``joe``: clean 3%, the others 12-26%; ``benchmarks/speech_bench.py``
measures it on 200):

=================  ===================================================================
``clean``          the voice as synthesised
``stationary``     small office (RT60 0.2-0.4 s), talker 0.5-1.2 m, fan/HVAC noise
``reverberant``    large room (RT60 0.4-0.7 s target), talker 1-2 m, stationary noise
``babble``         canteen (RT60 0.3-0.5 s), talker 0.8-1.5 m, a crowd of 24 talkers
``point_source``   living room (RT60 0.3-0.5 s), a TV (music and a voice) at one point
=================  ===================================================================

At 8 dB, babble of five talkers took that ASR to 53% WER, and a single competing talker took
it (without the prompt) to 117%: far past "degraded but intelligible". A crowd and a TV remain.

Evaluation draws each clip's room, noise and lead-in from its seed (``bank="eval"``);
training augmentation (:class:`Augmenter`) draws a condition per clip on the fly, from rooms
of the disjoint ``"train"`` bank.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import fftconvolve

from s2g_bench.errors import ConfigError, UnknownObjectError
from s2g_bench.seeding import stable_seed
from s2g_bench.speech import noise as noise_lib
from s2g_bench.speech.audio import SAMPLE_RATE
from s2g_bench.speech.rooms import RoomBank, RoomSpec

PEAK = 0.9
TAIL_SECONDS = 0.5
FRAME = 400  # 25 ms frames for speech activity
BANK_SIZES = {"eval": 8, "train": 32}  # distinct rooms per condition


@dataclass(frozen=True)
class Condition:
    """A named acoustic condition."""

    name: str
    description: str
    room: RoomSpec | None  # None: no reverberation
    noise: str | None  # "stationary", "babble", "talker", "music", "television" or None
    snr_db: float = 8.0


CONDITIONS: dict[str, Condition] = {
    c.name: c
    for c in (
        Condition("clean", "no room, no noise", None, None),
        Condition(
            "stationary",
            "small office, fan/HVAC noise",
            RoomSpec((3.0, 2.5, 2.4), (5.0, 4.5, 3.0), (0.2, 0.4), (0.5, 1.2)),
            "stationary",
        ),
        Condition(
            "reverberant",
            "large reverberant room, talker further away, stationary noise",
            RoomSpec((6.0, 5.0, 2.8), (10.0, 8.0, 3.5), (0.4, 0.7), (1.0, 2.0)),
            "stationary",
        ),
        Condition(
            "babble",
            "canteen, a crowd of 24 talkers around the room",
            RoomSpec((6.0, 5.0, 2.7), (10.0, 8.0, 3.5), (0.3, 0.5), (0.8, 1.5)),
            "babble",
        ),
        Condition(
            "point_source",
            "living room, a TV (music and a voice) elsewhere in the room",
            RoomSpec((4.0, 3.5, 2.5), (7.0, 5.5, 3.0), (0.3, 0.5), (0.8, 1.5)),
            "television",
        ),
    )
}

_BANKS: dict[tuple[str, RoomSpec, str, int], RoomBank] = {}


def get_condition(name: str) -> Condition:
    try:
        return CONDITIONS[name]
    except KeyError:
        raise UnknownObjectError(
            f"unknown condition {name!r}; known: {', '.join(CONDITIONS)}"
        ) from None


def room_bank(condition: str | Condition, bank: str = "eval", size: int | None = None) -> RoomBank:
    """The (process-wide) room bank of a condition (``BANK_SIZES[bank]`` rooms by default)."""
    c = get_condition(condition) if isinstance(condition, str) else condition
    size = BANK_SIZES.get(bank, 8) if size is None else size
    if c.room is None:
        raise ConfigError(f"condition {c.name!r} has no room")
    key = (c.name, c.room, bank, size)
    if key not in _BANKS:
        _BANKS[key] = RoomBank(c.name, c.room, size, bank)
    return _BANKS[key]


def speech_power(x: np.ndarray, floor_db: float = 30.0) -> float:
    """Mean power over the active frames of ``x`` (within ``floor_db`` of the loudest frame)."""
    n = max(len(x) // FRAME, 1)
    frames = (
        np.asarray(x[: n * FRAME], dtype=np.float64).reshape(n, -1) if len(x) >= FRAME else x[None]
    )
    energy = np.mean(frames**2, axis=1)
    active = energy >= energy.max() * 10 ** (-floor_db / 10)
    return float(np.mean(energy[active]))


def snr_db(speech: np.ndarray, noise: np.ndarray) -> float:
    """SNR in dB of speech (over its active frames) to noise (over all of it)."""
    return 10 * np.log10(
        speech_power(speech) / max(float(np.mean(np.asarray(noise, np.float64) ** 2)), 1e-20)
    )


def apply(
    x: np.ndarray,
    condition: str | Condition,
    rng: np.random.Generator,
    *,
    bank: str = "eval",
    snr: float | None = None,
) -> np.ndarray:
    """Puts clean 16 kHz speech ``x`` in a condition; returns (M,) float32 with peak 0.9.

    Args:
        x: (N,) clean speech.
        condition: a condition name or :class:`Condition`.
        rng: draws the room, the noise and the lead-in.
        bank: ``"eval"`` or ``"train"`` rooms.
        snr: overrides the condition's SNR in dB.
    """
    c = get_condition(condition) if isinstance(condition, str) else condition
    x = np.asarray(x, dtype=np.float32)
    if c.room is None and c.noise is None:
        return x.copy()
    if c.room is not None:
        room = room_bank(c, bank).room(int(rng.integers(1 << 30)))
        h = room.talker
        y = fftconvolve(x, h)[: len(x) + int(TAIL_SECONDS * SAMPLE_RATE)]
    else:
        room, y = None, x.astype(np.float64)
    lead = int(rng.uniform(0.1, 0.4) * SAMPLE_RATE) if c.noise is not None else 0
    y = np.concatenate([np.zeros(lead), y])
    if c.noise is not None:
        n = len(y)
        if c.noise == "stationary":
            noise = noise_lib.stationary(rng, n)
        elif c.noise == "babble":
            noise = noise_lib.babble(rng, n, room.others if room is not None else np.ones((1, 1)))
        elif c.noise in ("talker", "music", "television"):
            source = room.others[0] if room is not None else np.ones(1)
            make = {
                "talker": noise_lib.talker,
                "music": noise_lib.music,
                "television": noise_lib.television,
            }[c.noise]
            noise = fftconvolve(make(rng, n), source)[:n]
        else:
            raise ConfigError(f"unknown noise kind {c.noise!r}")
        target = c.snr_db if snr is None else snr
        alpha = np.sqrt(
            speech_power(y) / (np.mean(noise.astype(np.float64) ** 2) * 10 ** (target / 10))
        )
        y = y + alpha * noise
    peak = float(np.max(np.abs(y)))
    return (y * (PEAK / peak)).astype(np.float32)


def apply_seeded(x: np.ndarray, condition: str, seed: int, **kwargs: object) -> np.ndarray:
    """:func:`apply` with the generator seeded from (condition, seed): reproducible evaluation."""
    rng = np.random.default_rng(stable_seed("acoustics", condition, int(seed)))
    return apply(x, condition, rng, **kwargs)  # type: ignore[arg-type]


class Augmenter:
    """On-the-fly training augmentation: a random condition per clip, from the train bank.

    Args:
        conditions: the names to draw from (default: the four noisy conditions).
        p_clean: probability of leaving a clip clean.
        snr_range: SNR drawn uniformly in this range (dB), around the default 8 dB.
        seed: seeds the augmenter's own generator.
    """

    def __init__(
        self,
        conditions: tuple[str, ...] = ("stationary", "reverberant", "babble", "point_source"),
        p_clean: float = 0.2,
        snr_range: tuple[float, float] = (5.0, 20.0),
        seed: int | None = None,
    ) -> None:
        for name in conditions:
            get_condition(name)
        self.conditions, self.p_clean, self.snr_range = conditions, p_clean, snr_range
        self.rng = np.random.default_rng(seed)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        if self.rng.random() < self.p_clean:
            return np.asarray(x, dtype=np.float32).copy()
        name = self.conditions[int(self.rng.integers(len(self.conditions)))]
        return apply(x, name, self.rng, bank="train", snr=float(self.rng.uniform(*self.snr_range)))
