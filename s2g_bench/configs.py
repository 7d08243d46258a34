"""Frozen dataclass configs read back from JSON (cards, checkpoints) and TOML (recipes)."""

from __future__ import annotations

import dataclasses
from typing import Any, TypeVar

from s2g_bench.errors import ConfigError

T = TypeVar("T")


def config_from_dict(cls: type[T], d: dict[str, Any], what: str) -> T:
    """Builds ``cls`` from a plain mapping: lists become tuples, unknown keys are refused.

    Args:
        cls: A dataclass whose nested config fields the caller has already built.
        d: The field values; missing fields keep their defaults.
        what: What the mapping is, for the error message ("teacher config").

    Raises:
        ConfigError: ``d`` is not a mapping or names a field ``cls`` does not have.
    """
    if not isinstance(d, dict):
        raise ConfigError(f"{what} must be a table, got {d!r}")
    known = [f.name for f in dataclasses.fields(cls)]  # type: ignore[arg-type]
    unknown = sorted(set(d) - set(known))
    if unknown:
        raise ConfigError(f"{what}: unknown key(s) {unknown}; known: {', '.join(known)}")
    values = {k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}
    try:
        return cls(**values)
    except TypeError as exc:  # a wrong kind of value deep inside the constructor
        raise ConfigError(f"{what}: {exc}") from exc
