"""Typed, frozen configuration of the tabletop envs, built from JSON-serializable kwargs."""

from __future__ import annotations

from dataclasses import dataclass

from s2g_bench.errors import ConfigError
from s2g_bench.sim.camera_noise import CameraNoise, resolve_camera_noise

OBJECT_SPLITS = ("seen", "unseen", "all")


@dataclass(frozen=True)
class EnvConfig:
    """Settings shared by every tabletop env.

    Attributes:
        width: Head-camera image width, pixels.
        height: Head-camera image height, pixels.
        camera_noise: Poisson-Gaussian noise on the RGB observation, or None.
        object_split: Which categories appear: ``"seen"``, ``"unseen"`` or ``"all"``.
        num_objects: Inclusive (min, max) objects on the table; each reset draws one count.
        settle_time: Seconds of physics after placing objects, before the first observation.
        hold_time: Seconds a lifted object must stay held before the attempt is scored.
        lift_threshold: Metres above its rest height an object must be held for success.
        speech: Whether observations carry the spoken instruction (``speech``,
            ``speech_length``); synthesis costs ~0.25 s per new command (then cached).
        voices: Voice selection: ``"training"``, ``"unseen"``, ``"all"``, ``"user"`` or names.
        acoustic_condition: A condition name, a list of names to draw from, or ``"all"``.
        phrasing: Instruction templates, ``"train"`` or ``"heldout"``.
        max_speech_seconds: Length the ``speech`` observation is padded to.
    """

    width: int = 224
    height: int = 224
    camera_noise: CameraNoise | None = None
    object_split: str = "seen"
    num_objects: tuple[int, int] = (1, 6)
    settle_time: float = 0.3
    hold_time: float = 0.5
    lift_threshold: float = 0.05
    speech: bool = True
    voices: str | tuple[str, ...] = "training"
    acoustic_condition: str | tuple[str, ...] = "clean"
    phrasing: str = "train"
    max_speech_seconds: float = 8.0

    def __post_init__(self) -> None:
        if not (16 <= self.width <= 1024 and 16 <= self.height <= 1024):
            raise ConfigError(
                f"resolution must be 16-1024 pixels a side, got {self.width}x{self.height}"
            )
        if self.object_split not in OBJECT_SPLITS:
            raise ConfigError(
                f"object_split must be one of {OBJECT_SPLITS}, got {self.object_split!r}"
            )
        lo, hi = self.num_objects
        if not 1 <= lo <= hi <= 8:
            raise ConfigError(f"num_objects must satisfy 1 <= min <= max <= 8, got {lo, hi}")


def make_config(
    resolution: int | list[int] | tuple[int, int] = 224,
    camera_noise: str | dict | None = None,
    object_split: str = "seen",
    num_objects: int | list[int] | tuple[int, int] = (1, 6),
    **overrides,
) -> EnvConfig:
    """Builds an :class:`EnvConfig` from the envs' JSON-serializable kwargs.

    Args:
        resolution: Square side in pixels, or ``[width, height]``.
        camera_noise: ``"none"``, ``"mild"``, ``"severe"``, ``{"lam": .., "sigma": ..}`` or None.
        object_split: ``"seen"``, ``"unseen"`` or ``"all"``.
        num_objects: A fixed count or an inclusive ``[min, max]``.
        **overrides: Other :class:`EnvConfig` fields by name.
    """
    if isinstance(resolution, int):
        width = height = resolution
    elif isinstance(resolution, list | tuple) and len(resolution) == 2:
        width, height = (int(x) for x in resolution)
    else:
        raise ConfigError(f"resolution must be an int or [width, height], got {resolution!r}")
    if isinstance(num_objects, int):
        count = (num_objects, num_objects)
    elif isinstance(num_objects, list | tuple) and len(num_objects) == 2:
        count = (int(num_objects[0]), int(num_objects[1]))
    else:
        raise ConfigError(f"num_objects must be an int or [min, max], got {num_objects!r}")
    for key in ("voices", "acoustic_condition"):
        if isinstance(overrides.get(key), list):
            overrides[key] = tuple(overrides[key])
    known = set(EnvConfig.__dataclass_fields__) - {
        "width",
        "height",
        "camera_noise",
        "object_split",
        "num_objects",
    }
    unknown = set(overrides) - known
    if unknown:
        raise ConfigError(f"unknown env option(s) {sorted(unknown)}; known: {sorted(known)}")
    return EnvConfig(
        width=width,
        height=height,
        camera_noise=resolve_camera_noise(camera_noise),
        object_split=object_split,
        num_objects=count,
        **overrides,
    )
