"""Benchmark suites as data: ``tasks/<name>.toml`` read into frozen dataclasses and validated.

A suite names its policies, its conditions (voice x acoustic condition x camera noise), how
many re-runs (seeds), and what to run: detection on the first ``items`` samples of the
dataset's test split, and execution of ``episodes`` episodes per object split in an env::

    name = "quick"
    seed = 0
    reruns = 1
    policies = ["gt-oracle", "random", "text-oracle", "whisper-cascade"]
    conditions = [{voice = "joe", acoustic = "clean", camera = "none"}]
    # or a grid, every combination in order (voice selections such as "unseen" allowed):
    # [grid]
    # voices = ["joe", "unseen"]
    # acoustic = ["clean", "babble"]
    # camera = ["none"]
    [detection]
    items = 100            # 0 skips detection
    batch_size = 16        # items a policy scores a call (1: one at a time, as before)
    latency_every = 4      # every 4th item is also timed alone, for the latency table
    [execution]
    env = "S2G-SingleObject-v0"
    episodes = 3           # per object split; 0 skips execution
    object_splits = ["seen", "unseen"]
    # S2G-MultiObject-v0 only (the defaults shown):
    # order = "any"            # the paper's protocol; also scores "strict" (the spoken order)
    # num_targets = [2, 3]     # targets a command names
    # speech_segments = "whole"  # one utterance of the whole command; "oracle": one per target

A condition may also name a ``task``, ``"single"`` (``S2G-SingleObject-v0``) or ``"multi"``
(``S2G-MultiObject-v0``), to run both in one suite (``[grid]`` takes ``task = ["single",
"multi"]``; its name gains ``/single`` or ``/multi``); without one it runs ``execution.env``.
A suite whose conditions name tasks runs no detection.

A suite may also say where its networks run (``device = "cpu"``, the default, ``"cuda"`` or
``"auto"``; :mod:`s2g_bench.device`). :meth:`Suite.override` applies the command line's
``--reruns --policies --voices --conditions --camera-noise --seed --items --episodes
--batch-size --device``.
"""

from __future__ import annotations

import itertools
import tomllib
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from s2g_bench.configs import config_from_dict
from s2g_bench.errors import ConfigError, UnknownObjectError
from s2g_bench.paths import tasks_dir

CAMERA_LEVELS = ("none", "mild", "severe", "mild-255", "severe-255")  # sim.camera_noise presets
TASK_ENVS = {"single": "S2G-SingleObject-v0", "multi": "S2G-MultiObject-v0"}  # Condition.task
SPEECH_SEGMENTS = ("whole", "oracle")
_TOP_KEYS = {"name", "description", "seed", "reruns", "policies", "conditions", "grid"}
_TOP_KEYS |= {"detection", "execution", "device"}


@dataclass(frozen=True)
class Condition:
    """What a policy hears and sees: a voice, an acoustic condition and a camera noise level,
    and, for a suite that runs both envs, the ``task`` (``"single"`` or ``"multi"``; "" runs
    the suite's ``execution.env``)."""

    voice: str
    acoustic: str = "clean"
    camera: str = "none"
    task: str = ""

    def __post_init__(self) -> None:
        from s2g_bench.speech import acoustics, voices

        voices.get_voice(self.voice)  # UnknownObjectError naming the known voices
        acoustics.get_condition(self.acoustic)
        if self.camera not in CAMERA_LEVELS:
            raise UnknownObjectError(
                f"unknown camera noise {self.camera!r}; known: {', '.join(CAMERA_LEVELS)}"
            )
        if self.task and self.task not in TASK_ENVS:
            raise UnknownObjectError(
                f"unknown task {self.task!r}; known: {', '.join(TASK_ENVS)} (or none)"
            )

    @property
    def name(self) -> str:
        """``voice/acoustic/camera``, e.g. ``joe/clean/none``, and ``/task`` when it has one."""
        return f"{self.voice}/{self.acoustic}/{self.camera}" + (
            f"/{self.task}" if self.task else ""
        )


@dataclass(frozen=True)
class DetectionConfig:
    """The rectangle metric on the dataset's test split.

    Attributes:
        items: How many test samples, from the first; 0 skips detection.
        dataset: Dataset folder; "" uses the default 15K dataset when it holds enough test
            samples, else generates a test-only one under ``.cache/datasets/``.
        batch_size: Items a policy scores in one call
            (:meth:`~s2g_bench.policies.base.GraspPolicy.act_batch`); 1 scores every item
            alone, as before batching.
        latency_every: Test item ``i`` with ``i % latency_every == 0`` is scored by a single
            ``act`` call under every condition, timed for the latency table; the others in
            batches (with ``batch_size`` 1 every item is timed).
    """

    items: int = 0
    dataset: str = ""
    batch_size: int = 16
    latency_every: int = 4

    def __post_init__(self) -> None:
        if self.items < 0:
            raise ConfigError(f"detection.items must be >= 0, got {self.items}")
        for name in ("batch_size", "latency_every"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ConfigError(f"detection.{name} must be a whole number >= 1, got {value!r}")


@dataclass(frozen=True)
class ExecutionConfig:
    """Physical grasping in an env.

    Attributes:
        env: ``S2G-SingleObject-v0`` or ``S2G-MultiObject-v0``.
        episodes: Episodes per object split and condition; 0 skips execution.
        object_splits: Category splits to draw objects from; each gives S or U.
        resolution: Head-camera side, pixels (the learned policies need 224).
        order: The multi-object env's rule: ``"any"`` (the paper's protocol: every named
            object, in any order, one spare attempt; the rows also score ``"strict"``) or
            ``"strict"`` (in the spoken order, the episode ending at the first miss).
        num_targets: Objects a multi-object command names, an inclusive ``(min, max)`` in
            [2, 3].
        speech_segments: What a speech policy hears at each step of a sequence: ``"whole"``,
            the one utterance of the whole command (every policy's input, the default), or
            ``"oracle"``, a clip of the next target's command alone ("grasp the bottle"),
            segmented from the true text: an analysis option no user could give.
    """

    env: str = "S2G-SingleObject-v0"
    episodes: int = 0
    object_splits: tuple[str, ...] = ("seen", "unseen")
    resolution: int = 224
    order: str = "any"
    num_targets: tuple[int, int] = (2, 3)
    speech_segments: str = "whole"

    def __post_init__(self) -> None:
        from s2g_bench.envs.config import OBJECT_SPLITS
        from s2g_bench.envs.registration import ALL_ENVS

        if self.env not in ALL_ENVS:
            raise UnknownObjectError(f"unknown env {self.env!r}; known: {', '.join(ALL_ENVS)}")
        if self.episodes < 0:
            raise ConfigError(f"execution.episodes must be >= 0, got {self.episodes}")
        bad = [s for s in self.object_splits if s not in OBJECT_SPLITS]
        if bad or not self.object_splits:
            raise ConfigError(f"execution.object_splits must be from {OBJECT_SPLITS}, got {bad}")
        from s2g_bench.envs.multi_object import ORDERS, _target_counts

        if self.order not in ORDERS:
            raise ConfigError(f"execution.order must be one of {ORDERS}, got {self.order!r}")
        object.__setattr__(self, "num_targets", _target_counts(self.num_targets))
        if self.speech_segments not in SPEECH_SEGMENTS:
            raise ConfigError(
                f"execution.speech_segments must be one of {SPEECH_SEGMENTS}, "
                f"got {self.speech_segments!r}"
            )

    def env_for(self, task: str = "") -> tuple[str, dict[str, Any]]:
        """The env id and its kwargs beyond resolution, camera noise, split and speech, for a
        condition's ``task`` ("" is :attr:`env`)."""
        env = TASK_ENVS.get(task, self.env)
        if env == "S2G-MultiObject-v0":
            return env, {"order": self.order, "num_targets": list(self.num_targets)}
        return env, {}


@dataclass(frozen=True)
class Suite:
    """A benchmark suite (see the module docstring for the file format)."""

    name: str
    policies: tuple[str, ...]
    conditions: tuple[Condition, ...]
    description: str = ""
    seed: int = 0
    reruns: int = 1
    detection: DetectionConfig = field(default_factory=DetectionConfig)
    execution: ExecutionConfig = field(default_factory=ExecutionConfig)
    device: str = "cpu"

    def __post_init__(self) -> None:
        from s2g_bench.device import check_device_name
        from s2g_bench.policies.registry import check_known

        check_device_name(self.device)

        if self.reruns < 1:
            raise ConfigError(f"reruns must be >= 1, got {self.reruns}")
        if not self.policies:
            raise ConfigError(f"suite {self.name!r} lists no policies")
        for name in self.policies:
            check_known(name)
        if not self.conditions:
            raise ConfigError(f"suite {self.name!r} has no conditions")
        if len(set(self.conditions)) != len(self.conditions):
            raise ConfigError(f"suite {self.name!r} repeats a condition")
        if self.detection.items and any(c.task for c in self.conditions):
            raise ConfigError(
                f"suite {self.name!r}: conditions that name a task run execution only; "
                "set detection.items = 0"
            )

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["conditions"] = [{**asdict(c), "name": c.name} for c in self.conditions]
        return d

    def override(
        self,
        *,
        reruns: int | None = None,
        policies: Sequence[str] | None = None,
        voices: Sequence[str] | None = None,
        acoustic: Sequence[str] | None = None,
        camera: Sequence[str] | None = None,
        seed: int | None = None,
        items: int | None = None,
        episodes: int | None = None,
        batch_size: int | None = None,
        device: str | None = None,
    ) -> Suite:
        """A copy with the given fields replaced.

        ``voices``, ``acoustic`` and ``camera`` replace that axis: the conditions become every
        combination of the given (or, for an axis not given, the suite's own) values.
        """
        s = self
        if voices or acoustic or camera:  # the tasks, if any, are kept
            axes = [list(dict.fromkeys(getattr(c, k) for c in s.conditions)) for k in _AXES]
            given = (_voice_names(voices) if voices else None, acoustic, camera, None)
            axes = [list(g) if g else a for g, a in zip(given, axes, strict=True)]
            s = replace(s, conditions=_grid(*axes))
        if policies:
            s = replace(s, policies=tuple(dict.fromkeys(policies)))
        if reruns is not None:
            s = replace(s, reruns=reruns)
        if seed is not None:
            s = replace(s, seed=seed)
        if items is not None:
            s = replace(s, detection=replace(s.detection, items=items))
        if episodes is not None:
            s = replace(s, execution=replace(s.execution, episodes=episodes))
        if batch_size is not None:
            s = replace(s, detection=replace(s.detection, batch_size=batch_size))
        if device is not None:
            s = replace(s, device=device)
        return s


_AXES = ("voice", "acoustic", "camera", "task")


def _voice_names(selection: Sequence[str]) -> list[str]:
    """Voice names and sets (``"unseen"``, ``"user"``...) expanded, in order."""
    from s2g_bench.speech.voices import resolve_voices

    return list(dict.fromkeys(v for sel in selection for v in resolve_voices(sel)))


def _grid(
    voices: Sequence[str],
    acoustic: Sequence[str],
    camera: Sequence[str],
    tasks: Sequence[str] = ("",),
) -> tuple[Condition, ...]:
    return tuple(
        Condition(v, a, c, t) for v, a, c, t in itertools.product(voices, acoustic, camera, tasks)
    )


def list_suites() -> tuple[str, ...]:
    """Names of the suites in ``tasks/``."""
    return tuple(sorted(p.stem for p in tasks_dir().glob("*.toml")))


def parse_suite(data: dict[str, Any], where: str = "suite") -> Suite:
    """A :class:`Suite` from a parsed TOML table (raises :class:`ConfigError` on bad keys)."""
    unknown = set(data) - _TOP_KEYS
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {sorted(unknown)}; known: {sorted(_TOP_KEYS)}")
    if ("conditions" in data) == ("grid" in data):
        raise ConfigError(f"{where}: give either 'conditions' or a [grid], not both or neither")
    if "grid" in data:
        g = data["grid"]
        if not isinstance(g, dict) or set(g) - {"voices", "acoustic", "camera", "task"}:
            raise ConfigError(f"{where}: [grid] takes voices, acoustic, camera and task lists")
        conditions = _grid(
            _voice_names(g.get("voices", ["joe"])),
            g.get("acoustic", ["clean"]),
            g.get("camera", ["none"]),
            g.get("task", [""]),
        )
    else:
        conditions = tuple(
            config_from_dict(Condition, c, f"{where}: condition") for c in data["conditions"]
        )
    return Suite(
        name=str(data.get("name", where)),
        description=str(data.get("description", "")),
        seed=int(data.get("seed", 0)),
        reruns=int(data.get("reruns", 1)),
        policies=tuple(data.get("policies", ())),
        conditions=conditions,
        detection=config_from_dict(
            DetectionConfig, data.get("detection", {}), f"{where}: [detection]"
        ),
        execution=config_from_dict(
            ExecutionConfig, data.get("execution", {}), f"{where}: [execution]"
        ),
        device=str(data.get("device", "cpu")),
    )


def load_suite(name_or_path: str | Path) -> Suite:
    """The suite ``tasks/<name>.toml``, or one read from a ``.toml`` path.

    Raises:
        UnknownObjectError: no such suite (the message lists those in ``tasks/``).
        ConfigError: the file does not parse or holds unknown or invalid values.
    """
    path = Path(name_or_path)
    if path.suffix != ".toml":
        path = tasks_dir() / f"{name_or_path}.toml"
    if not path.is_file():
        raise UnknownObjectError(
            f"unknown suite {str(name_or_path)!r}; known: {', '.join(list_suites()) or 'none'}"
        )
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML ({exc})") from exc
    return parse_suite(data, where=str(path))
