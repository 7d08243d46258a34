"""Typed, frozen configuration of the tabletop envs, built from JSON-serializable kwargs.

Every setting is checked where it is given: a bad value raises :class:`ConfigError` naming the
setting, the value and what is allowed, before any world is built.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from s2g_bench.errors import ConfigError, S2GError
from s2g_bench.sim.camera_noise import NOISE_PRESETS, CameraNoise, resolve_camera_noise
from s2g_bench.sim.grasp_exec import LIFT_HEIGHT
from s2g_bench.speech.commands import TEMPLATES
from s2g_bench.speech.speak import CONDITION_NAMES

OBJECT_SPLITS = ("seen", "unseen", "all")
SIDE_RANGE = (16, 1024)  # pixels, each side of the head-camera image
MAX_OBJECTS = 8
MAX_SECONDS = 10.0  # settle_time and hold_time
MAX_NOISE_LAM = 1e6  # beyond it the shot noise is below a grey level: use camera_noise=None
_NUMBERS = (  # (field, low, high, what, low excluded)
    ("settle_time", 0.0, MAX_SECONDS, "number of seconds", False),
    ("hold_time", 0.0, MAX_SECONDS, "number of seconds", False),
    ("lift_threshold", 0.0, LIFT_HEIGHT, "number of metres", True),
    ("max_speech_seconds", 1.0, 60.0, "number of seconds", False),
)


def _is_int(value: Any) -> bool:
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)


def _is_real(value: Any) -> bool:
    return _is_int(value) or isinstance(value, float | np.floating)


def _number(
    name: str, value: Any, lo: float, hi: float, unit: str = "number", lo_open: bool = False
) -> float:
    """``value`` as a float in [lo, hi] (or (lo, hi]); a ConfigError naming ``name`` otherwise."""
    ok = _is_real(value) and math.isfinite(float(value))
    ok = ok and (lo < float(value) if lo_open else lo <= float(value)) and float(value) <= hi
    if not ok:
        interval = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
        raise ConfigError(f"{name} must be a {unit} in {interval}, got {value!r}")
    return float(value)


def _names(name: str, value: Any, allowed: tuple[str, ...] | None) -> str | tuple[str, ...]:
    """A name or a non-empty tuple of names, each in ``allowed`` (None: any string)."""
    items = (value,) if isinstance(value, str) else value
    ok = isinstance(items, tuple) and len(items) > 0 and all(isinstance(v, str) for v in items)
    if ok and allowed is not None:
        ok = all(v in allowed for v in items)
    if not ok:
        what = "a name" if allowed is None else f"one of {allowed}"
        raise ConfigError(f"{name} must be {what} or a non-empty list of them, got {value!r}")
    return value


@dataclass(frozen=True)
class EnvConfig:
    """Settings shared by every tabletop env.

    Attributes:
        width: Head-camera image width, pixels (16-1024).
        height: Head-camera image height, pixels (16-1024).
        camera_noise: Poisson-Gaussian noise on the RGB observation, or None.
        object_split: Which categories appear: ``"seen"``, ``"unseen"`` or ``"all"``.
        num_objects: Inclusive (min, max) objects on the table, 1 <= min <= max <= 8; each
            reset draws one count.
        settle_time: Seconds of physics after placing objects, before the first observation,
            in [0, 10].
        hold_time: Seconds a lifted object must stay held before the attempt is scored, in
            [0, 10].
        lift_threshold: Metres above its rest height an object must be held for success, in
            (0, 0.14] (the plan lifts the hand 0.14 m).
        speech: Whether observations carry the spoken instruction (``speech``,
            ``speech_length``); synthesis costs ~0.25 s per new command (then cached).
        voices: Voice selection: ``"training"``, ``"unseen"``, ``"all"``, ``"user"`` or names.
        acoustic_condition: A condition name, a list of names to draw from, or ``"all"``.
        phrasing: Instruction templates, ``"train"`` or ``"heldout"``.
        max_speech_seconds: Length the ``speech`` observation is padded to, in [1, 60].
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
        lo_px, hi_px = SIDE_RANGE
        if not all(_is_int(s) and lo_px <= s <= hi_px for s in (self.width, self.height)):
            raise ConfigError(
                f"resolution must be {lo_px}-{hi_px} pixels a side (integers), got "
                f"{self.width!r}x{self.height!r}"
            )
        if self.camera_noise is not None and not isinstance(self.camera_noise, CameraNoise):
            raise ConfigError(
                f"camera_noise must be a CameraNoise or None, got {self.camera_noise!r}"
            )
        if not isinstance(self.object_split, str) or self.object_split not in OBJECT_SPLITS:
            raise ConfigError(
                f"object_split must be one of {OBJECT_SPLITS}, got {self.object_split!r}"
            )
        count = self.num_objects
        if not (
            isinstance(count, tuple)
            and len(count) == 2
            and all(_is_int(c) for c in count)
            and 1 <= count[0] <= count[1] <= MAX_OBJECTS
        ):
            raise ConfigError(
                f"num_objects must be an integer or [min, max] integers with "
                f"1 <= min <= max <= {MAX_OBJECTS}, got {count!r}"
            )
        set_ = object.__setattr__  # frozen: numbers are normalised to floats once, here
        for name, lo, hi, unit, lo_open in _NUMBERS:
            set_(self, name, _number(name, getattr(self, name), lo, hi, unit, lo_open))
        if not isinstance(self.speech, bool | np.bool_):
            raise ConfigError(f"speech must be true or false, got {self.speech!r}")
        set_(self, "speech", bool(self.speech))
        _names("voices", self.voices, None)
        one = isinstance(self.acoustic_condition, str)
        _names(
            "acoustic_condition",
            self.acoustic_condition,
            ("all", *CONDITION_NAMES) if one else CONDITION_NAMES,
        )
        if not isinstance(self.phrasing, str) or self.phrasing not in TEMPLATES:
            raise ConfigError(f"phrasing must be one of {tuple(TEMPLATES)}, got {self.phrasing!r}")
        if self.speech:
            self._check_voices()

    def _check_voices(self) -> None:
        from s2g_bench.speech.voices import resolve_voices

        try:
            resolve_voices(self.voices)
        except S2GError as exc:
            raise ConfigError(f"voices={self.voices!r}: {exc}") from None


def _pair(name: str, value: Any, what: str) -> tuple[Any, Any]:
    """An int as (n, n) or a 2-list as a tuple; the checks of the values are EnvConfig's."""
    if _is_int(value):
        return value, value
    if isinstance(value, list | tuple) and len(value) == 2:
        return value[0], value[1]
    raise ConfigError(f"{name} must be {what}, got {value!r}")


def _camera_noise(spec: Any) -> CameraNoise | None:
    """Checks a camera noise setting before :func:`resolve_camera_noise` turns it into one."""
    if isinstance(spec, dict):
        if set(spec) != {"lam", "sigma"}:
            raise ConfigError(f"camera_noise dict needs exactly 'lam' and 'sigma', got {spec!r}")
        _number("camera_noise lam", spec["lam"], 0.0, MAX_NOISE_LAM, lo_open=True)
        _number("camera_noise sigma", spec["sigma"], 0.0, 1.0)
    elif not (
        spec is None
        or isinstance(spec, CameraNoise)
        or (isinstance(spec, str) and spec in NOISE_PRESETS)
    ):
        raise ConfigError(
            f"camera_noise must be one of {tuple(NOISE_PRESETS)}, a dict "
            f"{{'lam': .., 'sigma': ..}} or None, got {spec!r}"
        )
    noise = resolve_camera_noise(spec)
    if noise is not None:
        _number("camera_noise lam", noise.lam, 0.0, MAX_NOISE_LAM, lo_open=True)
    return noise


def make_config(
    resolution: int | list[int] | tuple[int, int] = 224,
    camera_noise: str | dict | None = None,
    object_split: str = "seen",
    num_objects: int | list[int] | tuple[int, int] = (1, 6),
    **overrides: Any,
) -> EnvConfig:
    """Builds an :class:`EnvConfig` from the envs' JSON-serializable kwargs.

    Args:
        resolution: Square side in pixels, or ``[width, height]`` (integers, 16-1024).
        camera_noise: ``"none"``, ``"mild"``, ``"severe"``, ``{"lam": .., "sigma": ..}`` (lam
            in (0, 1e6], sigma in [0, 1]) or None.
        object_split: ``"seen"``, ``"unseen"`` or ``"all"``.
        num_objects: A fixed count or an inclusive ``[min, max]`` (integers, 1-8).
        **overrides: Other :class:`EnvConfig` fields by name.

    Raises:
        ConfigError: for an unknown setting or a bad value, naming it and what is allowed.
    """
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
    width, height = _pair("resolution", resolution, "an integer or [width, height]")
    count = _pair("num_objects", num_objects, "an integer or [min, max]")
    for key in ("voices", "acoustic_condition"):
        if isinstance(overrides.get(key), list):
            overrides[key] = tuple(overrides[key])
    return EnvConfig(
        width=width,
        height=height,
        camera_noise=_camera_noise(camera_noise),
        object_split=object_split,
        num_objects=count,
        **overrides,
    )
