"""Seeded table layouts: which objects, where, and at what yaw.

Objects are placed by rejection sampling of their oriented xy bounding boxes (a separating-axis
test), so no two objects interpenetrate at reset. Each scene holds distinct categories so that a
command naming a category names exactly one object.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from s2g_bench.errors import ConfigError
from s2g_bench.sim.objects import ObjectInstance, sample_instance

_GAP = 0.012  # metres kept free between neighbouring objects' boxes
_TRIES_PER_OBJECT = 60


@dataclass(frozen=True)
class Region:
    """An axis-aligned rectangle on the table, metres, world frame."""

    x: tuple[float, float]
    y: tuple[float, float]


@dataclass(frozen=True)
class PlacedObject:
    """An object instance at its place on the table.

    Attributes:
        name: Body name in the model, e.g. ``"obj0"``.
        instance: The generated object.
        position: (3,) resting position of the object frame, metres, world frame.
        yaw: Rotation about world z, radians.
    """

    name: str
    instance: ObjectInstance
    position: np.ndarray
    yaw: float

    @property
    def category(self) -> str:
        return self.instance.category


@dataclass(frozen=True)
class Layout:
    """The objects of one scene, in placement order."""

    objects: tuple[PlacedObject, ...]

    def by_category(self, category: str) -> PlacedObject:
        for obj in self.objects:
            if obj.category == category:
                return obj
        raise ConfigError(f"no {category!r} in this scene: {[o.category for o in self.objects]}")


def footprint_box(instance: ObjectInstance) -> tuple[np.ndarray, np.ndarray]:
    """The (2,) xy minimum and maximum of an instance's vertices in its own frame, metres."""
    verts = np.concatenate([p.vertices for part in instance.parts for p in part.pieces])
    return verts[:, :2].min(axis=0), verts[:, :2].max(axis=0)


def _box_corners(lo: np.ndarray, hi: np.ndarray, centre: np.ndarray, yaw: float) -> np.ndarray:
    local = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
    local += np.sign(local) * (_GAP / 2)
    c, s = np.cos(yaw), np.sin(yaw)
    return local @ np.array([[c, s], [-s, c]]) + centre


def _overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Separating-axis test for two convex quadrilaterals (4, 2)."""
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        for normal in np.stack([-edges[:, 1], edges[:, 0]], axis=1):
            pa, pb = a @ normal, b @ normal
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True


def sample_layout(
    rng: np.random.Generator,
    categories: tuple[str, ...],
    num_objects: int,
    region: Region,
    table: Region,
    table_height: float,
    required: tuple[str, ...] = (),
) -> Layout:
    """Samples distinct categories and places one instance of each.

    Args:
        rng: Source of all randomness (categories, shapes, poses).
        categories: Categories to draw from.
        num_objects: Objects in the scene.
        region: Where object origins may lie (reachable and visible).
        table: The table top; every object's box must lie inside it.
        table_height: z of the table top, metres.
        required: Categories that must be in the scene (drawn first).

    Raises:
        ConfigError: If the categories cannot fill the scene or no layout fits.
    """
    if not 1 <= num_objects <= len(categories):
        raise ConfigError(
            f"num_objects={num_objects} must be between 1 and the {len(categories)} categories"
        )
    for attempt in range(20):
        rest = [c for c in categories if c not in required]
        drawn = rng.choice(rest, num_objects - len(required), replace=False)
        chosen = list(required) + list(drawn)
        placed: list[PlacedObject] = []
        boxes: list[np.ndarray] = []
        for i, category in enumerate(chosen):
            instance = sample_instance(str(category), rng)
            lo, hi = footprint_box(instance)
            for _ in range(_TRIES_PER_OBJECT):
                xy = np.array([rng.uniform(*region.x), rng.uniform(*region.y)])
                yaw = float(rng.uniform(-np.pi, np.pi))
                box = _box_corners(lo, hi, xy, yaw)
                inside = (
                    box[:, 0].min() > table.x[0]
                    and box[:, 0].max() < table.x[1]
                    and box[:, 1].min() > table.y[0]
                    and box[:, 1].max() < table.y[1]
                )
                if inside and not any(_overlap(box, other) for other in boxes):
                    break
            else:
                break  # This object found no room: draw a new scene.
            boxes.append(box)
            position = np.array([xy[0], xy[1], table_height + 0.002])
            placed.append(PlacedObject(f"obj{i}", instance, position, yaw))
        if len(placed) == num_objects:
            return Layout(tuple(placed))
        del attempt
    raise ConfigError(f"could not fit {num_objects} objects on the table in 20 attempts")
