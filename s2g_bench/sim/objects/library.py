"""The object library: seeded sampling of instances from the registered generators, checked
against their category's metadata (:mod:`s2g_bench.sim.catalog`)."""

from __future__ import annotations

import numpy as np

from s2g_bench.errors import UnknownObjectError
from s2g_bench.sim.catalog import category_info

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
from s2g_bench.sim.objects.instance import ObjectInstance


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
