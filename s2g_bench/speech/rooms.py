"""A seeded bank of simulated room impulse responses (pyroomacoustics image-source method).

Computing one shoebox room's RIRs takes 0.1-3 s, so rooms are drawn from a :class:`RoomSpec`
by index, computed the first time they are used and cached on disk; applying one is a 2-7 ms
convolution. Each room holds the RIR from the talker to the robot's microphone and from three
other positions (interferers, babble talkers). ``bank="eval"`` and ``bank="train"`` draw from
disjoint seeds, so evaluation rooms are never heard in training.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from s2g_bench.errors import ConfigError
from s2g_bench.seeding import stable_seed
from s2g_bench.speech.audio import SAMPLE_RATE
from s2g_bench.speech.cache import ArrayCache, content_key

N_OTHER = 3  # interferer / babble positions per room
BANKS = ("eval", "train")


@dataclass(frozen=True)
class RoomSpec:
    """Ranges that rooms of one kind are drawn from (uniformly)."""

    size_min: tuple[float, float, float]  # metres (length, width, height)
    size_max: tuple[float, float, float]
    rt60: tuple[float, float]  # target reverberation time range, seconds (Sabine)
    distance: tuple[float, float]  # talker-microphone distance range, metres
    air_absorption: bool = True


@dataclass(frozen=True)
class Room:
    """One simulated room: (1 + N_OTHER, L) impulse responses at 16 kHz and its geometry."""

    rirs: np.ndarray  # (4, L) float32: talker, then N_OTHER other sources
    size: tuple[float, float, float]
    rt60_target: float

    @property
    def talker(self) -> np.ndarray:
        return self.rirs[0]

    @property
    def others(self) -> np.ndarray:
        return self.rirs[1:]


def _inside(
    rng: np.random.Generator, size: np.ndarray, margin: float, height: tuple[float, float]
) -> np.ndarray:
    xy = rng.uniform(margin, size[:2] - margin)
    return np.array([xy[0], xy[1], rng.uniform(*height)])


def _layout(
    rng: np.random.Generator, spec: RoomSpec
) -> tuple[np.ndarray, float, np.ndarray, list[np.ndarray]]:
    size = rng.uniform(spec.size_min, spec.size_max)
    rt60 = float(rng.uniform(*spec.rt60))
    mic = _inside(rng, size, 0.5, (1.1, 1.5))  # a humanoid's head
    for _ in range(200):  # talker at the drawn distance, inside the room
        d = rng.uniform(*spec.distance)
        angle = rng.uniform(0, 2 * np.pi)
        talker = mic + np.array([d * np.cos(angle), d * np.sin(angle), rng.uniform(0.0, 0.4)])
        if np.all(talker[:2] > 0.3) and np.all(talker[:2] < size[:2] - 0.3):
            break
    else:
        talker = _inside(rng, size, 0.3, (1.2, 1.8))
    others: list[np.ndarray] = []
    while len(others) < N_OTHER:
        p = _inside(rng, size, 0.3, (0.8, 1.8))
        if np.linalg.norm(p - mic) > 1.0:
            others.append(p)
    return size, rt60, mic, [talker, *others]


def simulate(spec: RoomSpec, seed: int) -> Room:
    """Draws a room from ``spec`` with ``seed`` and computes its RIRs (slow: 0.1-3 s)."""
    import pyroomacoustics as pra

    rng = np.random.default_rng(seed)
    size, rt60, mic, sources = _layout(rng, spec)
    absorption, max_order = pra.inverse_sabine(rt60, size)
    room = pra.ShoeBox(
        size,
        fs=SAMPLE_RATE,
        materials=pra.Material(absorption),
        max_order=max_order,
        air_absorption=spec.air_absorption,
    )
    for s in sources:
        room.add_source(s)
    room.add_microphone(mic[:, None])
    room.compute_rir()
    rirs = [np.asarray(h, dtype=np.float32) for h in room.rir[0]]
    length = max(len(h) for h in rirs)
    stacked = np.zeros((len(rirs), length), dtype=np.float32)
    for i, h in enumerate(rirs):
        stacked[i, : len(h)] = h
    return Room(stacked, (float(size[0]), float(size[1]), float(size[2])), rt60)


class RoomBank:
    """Rooms of one kind, by index, computed lazily and cached on disk.

    Args:
        name: the bank's name (a condition name), part of the seeds.
        spec: what rooms to draw.
        size: how many distinct rooms the bank holds.
        bank: ``"eval"`` or ``"train"`` (disjoint seeds).
    """

    def __init__(self, name: str, spec: RoomSpec, size: int = 8, bank: str = "eval") -> None:
        if bank not in BANKS:
            raise ConfigError(f"bank must be one of {BANKS}, got {bank!r}")
        if size < 1:
            raise ConfigError(f"a room bank needs at least one room, got size={size}")
        self.name, self.spec, self.size, self.bank = name, spec, size, bank
        self._cache = ArrayCache("rir")
        self._rooms: dict[int, Room] = {}

    def room(self, index: int) -> Room:
        """The room ``index % size``."""
        index %= self.size
        if index not in self._rooms:
            seed = stable_seed("room", self.name, self.bank, index)
            key = content_key(kind="rir", spec=asdict(self.spec), seed=seed)
            rirs = self._cache.get(key)
            if rirs is None:
                room = simulate(self.spec, seed)
                self._cache.put(key, room.rirs)
            else:
                size, rt60, _, _ = _layout(np.random.default_rng(seed), self.spec)
                room = Room(rirs, (float(size[0]), float(size[1]), float(size[2])), rt60)
            self._rooms[index] = room
        return self._rooms[index]
