"""The object categories: one record type and one loader for ``assets/objects/categories.json``.

Everything that names objects reads them here: the object library (each category's parts and
mass), the envs' instructions, the speech grammar and its ASR vocabularies, the data's commands
and the students' KD-only commands. The module needs no simulation (no MuJoCo, no meshes), so
the speech side reads the names without building anything.

Schema: ``{"version": 1, "categories": [{"name", "display_name", "synonyms", "lvis_name",
"lvis_synset", "group", "parts", "grasp_parts", "split", "mass_range_g"}, ...]}``, checked on
load (names are snake_case and unique, grasp parts a non-empty subset of the parts, the split
``"seen"`` or ``"unseen"``, the mass range within :data:`MASS_RANGE`).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

from s2g_bench.errors import ConfigError, UnknownObjectError
from s2g_bench.paths import asset_path

Split = Literal["seen", "unseen", "all"]
MASS_RANGE = (0.020, 0.500)  # kg, every instance of every category
_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


@dataclass(frozen=True)
class Category:
    """One object category, as stored in ``categories.json``.

    A category made by hand (e.g. a small vocabulary for the grammar's tests) needs only the
    first fields: ``Category("mug", "mug", ("coffee mug",), ("handle", "body"))``; its
    ``parts`` default to its grasp parts.
    """

    name: str  # LVIS-style snake_case id, e.g. "cellular_telephone"
    display_name: str  # as spoken, e.g. "cell phone"
    synonyms: tuple[str, ...] = ()
    grasp_parts: tuple[str, ...] = ()  # the parts a command may name
    split: str = "seen"  # "seen" | "unseen" object split
    parts: tuple[str, ...] = ()  # every part of its generator; () means the grasp parts
    group: str = ""  # super-category used to spread the split
    lvis_name: str | None = None  # the LVIS category name where it differs, else None
    lvis_synset: str | None = None  # WordNet synset LVIS uses, e.g. "mug.n.04"; None if unsure
    mass_range_g: tuple[float, float] = (MASS_RANGE[0] * 1000, MASS_RANGE[1] * 1000)

    def __post_init__(self) -> None:
        if not self.parts:
            object.__setattr__(self, "parts", tuple(self.grasp_parts))

    @property
    def phrases(self) -> tuple[str, ...]:
        """Every way to say the object: display name first, then synonyms, no duplicates."""
        return tuple(dict.fromkeys((self.display_name, *self.synonyms)))

    @property
    def spoken_names(self) -> tuple[str, ...]:
        """The object library's name for :attr:`phrases`."""
        return self.phrases

    # Read-only mapping access (``info["display_name"]``, ``info.get("synonyms", [])``), so code
    # written against the JSON dicts keeps working.
    def __getitem__(self, key: str):
        if key not in self.__dataclass_fields__:
            raise KeyError(key)
        return getattr(self, key)

    def get(self, key: str, default=None):
        return getattr(self, key) if key in self.__dataclass_fields__ else default

    def keys(self) -> tuple[str, ...]:
        """The fields in the order ``categories.json`` writes them."""
        return _FIELDS


_FIELDS = (
    "name",
    "display_name",
    "synonyms",
    "lvis_name",
    "lvis_synset",
    "group",
    "parts",
    "grasp_parts",
    "split",
    "mass_range_g",
)


def _parse(entry: dict, filename: str) -> Category:
    name = entry.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        raise ConfigError(f"{filename}: bad category name {name!r}")
    parts, grasp_parts = tuple(entry["parts"]), tuple(entry["grasp_parts"])
    if not grasp_parts or not set(grasp_parts) <= set(parts):
        raise ConfigError(
            f"{name}: grasp_parts {grasp_parts} must be a non-empty subset of {parts}"
        )
    if entry["split"] not in ("seen", "unseen"):
        raise ConfigError(
            f"{name}: split must be one of ('seen', 'unseen'), got {entry['split']!r}"
        )
    lo, hi = (float(v) for v in entry["mass_range_g"])
    if not MASS_RANGE[0] * 1000 <= lo <= hi <= MASS_RANGE[1] * 1000:
        raise ConfigError(f"{name}: mass_range_g {[lo, hi]} must lie within 20-500 g")
    return Category(
        name=name,
        display_name=entry["display_name"],
        synonyms=tuple(entry["synonyms"]),
        grasp_parts=grasp_parts,
        split=entry["split"],
        parts=parts,
        group=entry["group"],
        lvis_name=entry.get("lvis_name"),
        lvis_synset=entry.get("lvis_synset"),
        mass_range_g=(lo, hi),
    )


@lru_cache(maxsize=1)
def load_categories() -> tuple[Category, ...]:
    """Every category of ``categories.json`` in file order, parsed and validated once."""
    filename = "categories.json"
    data = json.loads(asset_path("objects", filename).read_text())
    if not isinstance(data, dict) or "categories" not in data:
        raise ConfigError(f"{filename}: expected an object with a 'categories' list")
    if data.get("version") != 1:
        raise ConfigError(f"{filename}: unsupported version {data.get('version')!r}")
    infos = tuple(_parse(e, filename) for e in data["categories"])
    names = [c.name for c in infos]
    if len(set(names)) != len(names):
        raise ConfigError(f"{filename}: duplicate category names")
    return infos


@lru_cache(maxsize=1)
def _by_name() -> dict[str, Category]:
    return {c.name: c for c in load_categories()}


def categories(split: Split = "all") -> tuple[str, ...]:
    """Category names of a split ("seen", "unseen" or "all" of them), in file order."""
    if split not in ("seen", "unseen", "all"):
        raise ConfigError(f"split must be 'seen', 'unseen' or 'all', got {split!r}")
    return tuple(c.name for c in load_categories() if split == "all" or c.split == split)


def category_info(name: str) -> Category:
    """The category ``name``; raises :class:`UnknownObjectError` listing the known names."""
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
