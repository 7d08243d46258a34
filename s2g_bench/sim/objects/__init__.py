"""The object library: procedural, seeded LVIS-like objects built from convex pieces.

Typical use::

    rng = np.random.default_rng(0)
    inst = sample_instance("mug", rng)          # ObjectInstance, resting on z = 0
    body = add_to_spec(spec, inst, "obj0", (0.5, 0.0, 0.75), yaw=0.3)
    categories("unseen")                         # the held-out categories

Category metadata and the seen/unseen split live in ``assets/objects/categories.json``, read by
:mod:`s2g_bench.sim.catalog` (whose names this package also offers).
"""

from s2g_bench.sim.objects.builder import Builder
from s2g_bench.sim.objects.instance import GraspAnnotation, ObjectInstance, Part
from s2g_bench.sim.objects.library import sample_instance
from s2g_bench.sim.objects.materials import MATERIALS
from s2g_bench.sim.objects.mjspec import add_to_spec
from s2g_bench.sim.objects.primitives import ConvexPiece

# isort: split
# After the library: importing it binds the submodule ``categories`` (the generators) to this
# package, and the catalog's ``categories()`` must be the name that stays.
from s2g_bench.sim.catalog import (
    Category,
    categories,
    category_info,
    find_category,
    load_categories,
)

__all__ = [
    "MATERIALS",
    "Builder",
    "Category",
    "ConvexPiece",
    "GraspAnnotation",
    "ObjectInstance",
    "Part",
    "add_to_spec",
    "categories",
    "category_info",
    "find_category",
    "load_categories",
    "sample_instance",
]
