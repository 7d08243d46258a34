"""Recipes: the shipped policies' training configs as data (``recipes/<name>.toml``).

A recipe names its ``kind`` (``"teacher"`` or ``"student"``), a one-line ``description`` for
the card, and a ``[config]`` table holding the fields of
:class:`~s2g_bench.train.teacher.TrainConfig` or
:class:`~s2g_bench.student.train.StudentTrainConfig` (all but ``data`` and ``out``, which are
the machine's), with the model's fields under ``[config.model]``. ``train-teacher --recipe
NAME`` and ``train-student --recipe NAME`` train exactly that config; flags and ``--set
key=value`` (dotted keys, TOML values) override single fields. Each exported card records
the recipe's name, sha256 and any overrides (:meth:`Recipe.card_record`).

A recipe whose policy is not shipped yet (prepared for a later run) says ``shipped = false``:
it trains like any other, but no card under ``policies/`` is expected for it
(:func:`shipped_recipes`).
"""

from __future__ import annotations

import copy
import hashlib
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from s2g_bench.errors import ConfigError
from s2g_bench.paths import recipes_dir

KINDS = ("teacher", "student")


@dataclass(frozen=True)
class Recipe:
    """A parsed recipe file.

    Attributes:
        name: The file's stem (``teacher``, ``speech2grasp``, ...).
        kind: ``"teacher"`` or ``"student"``.
        description: What the trained policy is (its card's description).
        config: The ``[config]`` table with the overrides applied.
        sha256: The file's sha256, hex.
        overrides: The ``key=value`` overrides applied, in order.
        shipped: Whether ``policies/<name>`` holds the policy it trains (``shipped = false``
            in the file: not yet).
    """

    name: str
    kind: str
    description: str
    config: dict[str, Any]
    sha256: str
    overrides: tuple[str, ...] = field(default=())
    shipped: bool = True

    def card_record(self) -> dict[str, Any]:
        """What an exported card stores about the recipe it was trained from."""
        record: dict[str, Any] = {"name": self.name, "sha256": self.sha256}
        if self.overrides:
            record["overrides"] = list(self.overrides)
        return record


def known_recipes() -> tuple[str, ...]:
    """The names of the recipes under ``recipes/``."""
    return tuple(sorted(p.stem for p in recipes_dir().glob("*.toml")))


def shipped_recipes() -> tuple[str, ...]:
    """The recipes whose policies are shipped (all but those that say ``shipped = false``).

    Raises:
        ConfigError: a recipe is not valid TOML or its ``shipped`` is not a boolean.
    """
    paths = [recipe_path(name) for name in known_recipes()]
    return tuple(path.stem for path in paths if _shipped(_read(path)[1], path))


def _shipped(doc: dict[str, Any], path: Path) -> bool:
    value = doc.get("shipped", True)
    if not isinstance(value, bool):
        raise ConfigError(f"recipe {path}: shipped must be true or false, got {value!r}")
    return value


def _read(path: Path) -> tuple[bytes, dict[str, Any]]:
    raw = path.read_bytes()
    try:
        return raw, tomllib.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ConfigError(f"recipe {path}: not valid TOML ({exc})") from exc


def recipe_path(name_or_path: str | Path) -> Path:
    """A recipe file: a ``.toml`` path as given, else ``recipes/<name>.toml``.

    Raises:
        ConfigError: no such recipe (the known ones are named).
    """
    path = Path(name_or_path)
    if path.suffix != ".toml":
        path = recipes_dir() / f"{name_or_path}.toml"
    if not path.is_file():
        raise ConfigError(
            f"recipe {str(name_or_path)!r} not found (known: {', '.join(known_recipes())}, "
            "or a path to a .toml file)"
        )
    return path


def load_recipe(name_or_path: str | Path, kind: str, overrides: tuple[str, ...] = ()) -> Recipe:
    """Reads and checks a recipe of ``kind``, then applies ``overrides``.

    Args:
        name_or_path: A name under ``recipes/`` or a path to a ``.toml`` file.
        kind: The kind the caller trains (``"teacher"`` or ``"student"``).
        overrides: ``"key=value"`` strings, dotted keys into ``[config]`` (``model.widths``),
            values in TOML syntax (a bare word that is not TOML is read as a string).

    Raises:
        ConfigError: the file is missing, not TOML, of another kind, lacks ``[config]``, or an
            override is malformed.
    """
    path = recipe_path(name_or_path)
    raw, doc = _read(path)
    if doc.get("kind") != kind:
        raise ConfigError(
            f"recipe {path}: kind is {doc.get('kind')!r}, but this command trains a {kind} "
            f"(kinds: {', '.join(KINDS)})"
        )
    config = doc.get("config")
    if not isinstance(config, dict):
        raise ConfigError(f"recipe {path}: needs a [config] table of training fields")
    if {"data", "out"} & set(config):
        raise ConfigError(f"recipe {path}: data and out are the machine's; give them as flags")
    config = copy.deepcopy(config)
    for text in overrides:
        key, value = parse_override(text)
        set_dotted(config, key, value)
    return Recipe(
        name=path.stem,
        kind=kind,
        description=str(doc.get("description", "")),
        config=config,
        sha256=hashlib.sha256(raw).hexdigest(),
        overrides=tuple(overrides),
        shipped=_shipped(doc, path),
    )


def parse_override(text: str) -> tuple[str, Any]:
    """``"model.widths=[20, 40, 80, 160]"`` -> ``("model.widths", [20, 40, 80, 160])``.

    Raises:
        ConfigError: no ``=``, or an empty key.
    """
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key or any(not part for part in key.split(".")):
        raise ConfigError(f"--set takes KEY=VALUE with a dotted KEY, got {text!r}")
    try:
        return key, tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        return key, value.strip()  # a bare word: a string (a teacher's name, say)


def set_dotted(config: dict[str, Any], key: str, value: Any) -> None:
    """Sets ``config[a][b] = value`` for ``key`` ``"a.b"``, creating no new tables.

    Raises:
        ConfigError: a part of the key before the last names no table.
    """
    *tables, last = key.split(".")
    node = config
    for i, part in enumerate(tables):
        child = node.get(part)
        if not isinstance(child, dict):
            where = ".".join(tables[: i + 1])
            raise ConfigError(f"--set {key}: {where!r} is not a table of the recipe's config")
        node = child
    node[last] = value
