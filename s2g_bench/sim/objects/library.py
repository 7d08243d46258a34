"""The object library: category metadata (from ``assets/objects/categories.json``) and seeded
sampling of instances from the registered generators."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np

from s2g_bench.errors import ConfigError, UnknownObjectError
from s2g_bench.paths import asset_path

# Importing the category modules registers their generators.
from s2g_bench.sim.objects import (  # noqa: F401
    categories_electronics,
    categories_food,
    categories_home,
    categories_kitchen,
    categories_office,
    categories_tools,
)
from s2g_bench.sim.objects.builder import Builder
from s2g_bench.sim.objects.categories import GENERATORS
from s2g_bench.sim.objects.instance import MASS_RANGE, ObjectInstance

Split = Literal["seen", "unseen", "all"]
_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


@dataclass(frozen=True)
class CategoryInfo:
    """Metadata of one category, as stored in ``categories.json``."""

    name: str  # LVIS-style snake_case id, e.g. "cellular_telephone"
    display_name: str  # as spoken, e.g. "cell phone"
    synonyms: tuple[str, ...]
    lvis_name: str | None  # the LVIS category name where it differs in spelling, else the name
    lvis_synset: str | None  # WordNet synset LVIS uses, e.g. "mug.n.04"; None if unsure
    group: str  # super-category used to spread the split
    parts: tuple[str, ...]
    grasp_parts: tuple[str, ...]
    split: Literal["seen", "unseen"]
    mass_range_g: tuple[float, float]

    @property
    def spoken_names(self) -> tuple[str, ...]:
        """The display name, then the synonyms."""
        return (self.display_name, *self.synonyms)

    # Read-only mapping access (``info["display_name"]``, ``info.get("synonyms", [])``), so code
    # written against the JSON dicts keeps working.
    def __getitem__(self, key: str):
        if key not in self.__dataclass_fields__:
            raise KeyError(key)
        return getattr(self, key)

    def get(self, key: str, default=None):
        return getattr(self, key) if key in self.__dataclass_fields__ else default

    def keys(self) -> tuple[str, ...]:
        return tuple(self.__dataclass_fields__)


def _parse(entry: dict, splits: tuple[str, ...], filename: str) -> CategoryInfo:
    name = entry.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        raise ConfigError(f"{filename}: bad category name {name!r}")
    parts, grasp_parts = tuple(entry["parts"]), tuple(entry["grasp_parts"])
    if not grasp_parts or not set(grasp_parts) <= set(parts):
        raise ConfigError(
            f"{name}: grasp_parts {grasp_parts} must be a non-empty subset of {parts}"
        )
    if entry["split"] not in splits:
        raise ConfigError(f"{name}: split must be one of {splits}, got {entry['split']!r}")
    lo, hi = (float(v) for v in entry["mass_range_g"])
    if not MASS_RANGE[0] * 1000 <= lo <= hi <= MASS_RANGE[1] * 1000:
        raise ConfigError(f"{name}: mass_range_g {[lo, hi]} must lie within 20-500 g")
    return CategoryInfo(
        name=name,
        display_name=entry["display_name"],
        synonyms=tuple(entry["synonyms"]),
        lvis_name=entry.get("lvis_name"),
        lvis_synset=entry.get("lvis_synset"),
        group=entry["group"],
        parts=parts,
        grasp_parts=grasp_parts,
        split=entry["split"],
        mass_range_g=(lo, hi),
    )


def _read(filename: str, splits: tuple[str, ...]) -> tuple[CategoryInfo, ...]:
    """The categories of ``assets/objects/<filename>``, parsed and validated, in file order."""
    data = json.loads(asset_path("objects", filename).read_text())
    if data.get("version") != 1:
        raise ConfigError(f"{filename}: unsupported version {data.get('version')!r}")
    return tuple(_parse(e, splits, filename) for e in data["categories"])


@lru_cache(maxsize=1)
def load_categories() -> tuple[CategoryInfo, ...]:
    """All categories in file order, parsed and validated once."""
    infos = _read("categories.json", ("seen", "unseen"))
    names = [c.name for c in infos]
    if len(set(names)) != len(names):
        raise ConfigError("categories.json: duplicate category names")
    return infos


@lru_cache(maxsize=1)
def _by_name() -> dict[str, CategoryInfo]:
    return {c.name: c for c in load_categories()}


def categories(split: Split = "all") -> tuple[str, ...]:
    """Category names of a split ("seen", "unseen" or "all" of them), in file order."""
    if split not in ("seen", "unseen", "all"):
        raise ConfigError(f"split must be 'seen', 'unseen' or 'all', got {split!r}")
    return tuple(c.name for c in load_categories() if split == "all" or c.split == split)


def category_info(name: str) -> CategoryInfo:
    """Metadata of ``name``; raises :class:`UnknownObjectError` listing the known names."""
    try:
        return _by_name()[name]
    except KeyError:
        raise UnknownObjectError(
            f"unknown object category {name!r}; known: {', '.join(categories())}"
        ) from None


def find_category(text: str) -> str | None:
    """The category whose name, display name or a synonym equals ``text`` (case-insensitive),
    preferring exact names over synonyms; None when nothing matches."""
    key = " ".join(text.lower().replace("_", " ").split())
    for c in load_categories():
        if key == c.name.replace("_", " ") or key == c.display_name:
            return c.name
    for c in load_categories():
        if key in c.synonyms:
            return c.name
    return None


def sample_instance(category: str, rng: np.random.Generator) -> ObjectInstance:
    """A new random instance of ``category``; the same ``rng`` state gives the same instance.

    Geometry, colours and mass are all drawn from ``rng`` (the mass uniformly in the category's
    ``mass_range_g``, independently of the size).
    """
    info = category_info(category)
    gen = GENERATORS.get(category)
    if gen is None:
        raise UnknownObjectError(f"category {category!r} has metadata but no generator")
    builder = Builder(category, rng)
    gen(builder)
    unknown = set(builder.part_names) - set(info.parts)
    if unknown:
        raise UnknownObjectError(
            f"{category}: generator made parts {sorted(unknown)} not in {info.parts}"
        )
    lo, hi = info.mass_range_g
    return builder.build(float(rng.uniform(lo, hi)) / 1000.0)
