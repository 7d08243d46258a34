"""The immutable description of one sampled object: parts, mass and grasp annotations."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from s2g_bench.errors import ConfigError, UnknownObjectError
from s2g_bench.sim.catalog import MASS_RANGE
from s2g_bench.sim.objects.primitives import ConvexPiece

MIN_FRICTION = 0.7  # sliding friction floor: grasps must hold


def _frozen_array(value, shape: tuple[int, ...], what: str) -> np.ndarray:
    arr = np.array(value, dtype=np.float64)
    if arr.shape != shape or not np.all(np.isfinite(arr)):
        raise ConfigError(f"{what} must be a finite array of shape {shape}, got {value!r}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class GraspAnnotation:
    """A top-down parallel-jaw grasp on one part, in the object frame.

    The jaws approach vertically and close horizontally along ``axis`` at ``center``.
    """

    part: str
    center: np.ndarray  # (3,) metres: grasp centre at the height the fingers close
    axis: np.ndarray  # (3,) unit, horizontal (z = 0): closing direction
    width: float  # metres: the object's extent along ``axis`` through ``center``
    height: float  # metres: jaw height of the grasp rectangle
    top_z: float  # metres: top of the part above ``center`` (above the contacts if hollow)

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _frozen_array(self.center, (3,), "grasp center"))
        axis = _frozen_array(self.axis, (3,), "grasp axis")
        if abs(np.linalg.norm(axis) - 1.0) > 1e-6 or abs(axis[2]) > 1e-9:
            raise ConfigError(f"grasp axis must be a horizontal unit vector, got {axis}")
        object.__setattr__(self, "axis", axis)
        for name in ("width", "height"):
            if not float(getattr(self, name)) > 0.0:
                raise ConfigError(f"grasp {name} must be > 0 m, got {getattr(self, name)!r}")
        if self.top_z < self.center[2] - 1e-9:
            raise ConfigError(f"grasp top_z {self.top_z} is below its centre z {self.center[2]}")

    @property
    def angle(self) -> float:
        """Yaw of the closing axis in the object frame, radians in (-pi/2, pi/2]."""
        a = float(np.arctan2(self.axis[1], self.axis[0]))
        return a - np.pi if a > np.pi / 2 + 1e-12 else (a + np.pi if a <= -np.pi / 2 else a)


@dataclass(frozen=True, eq=False)
class Part:
    """A named part (handle, body, rim...) made of convex pieces sharing colour and material."""

    name: str
    pieces: tuple[ConvexPiece, ...]
    rgba: np.ndarray  # (4,) float in [0, 1]
    friction: float  # sliding friction coefficient
    mass: float = 0.0  # kg, this part's share of the instance mass
    material: str = ""

    def __post_init__(self) -> None:
        if not self.pieces:
            raise ConfigError(f"part {self.name!r} has no pieces")
        rgba = _frozen_array(self.rgba, (4,), f"rgba of part {self.name!r}")
        if np.any(rgba < 0.0) or np.any(rgba > 1.0):
            raise ConfigError(f"rgba of part {self.name!r} must lie in [0, 1], got {rgba}")
        object.__setattr__(self, "rgba", rgba)
        if not MIN_FRICTION <= self.friction <= 2.0:
            raise ConfigError(
                f"friction of part {self.name!r} must be in [{MIN_FRICTION}, 2], "
                f"got {self.friction}"
            )

    @property
    def piece_masses(self) -> np.ndarray:
        """The part mass split over its pieces by volume, (P,) kg."""
        vol = np.array([p.volume for p in self.pieces])
        return self.mass * vol / vol.sum()

    @property
    def bounds(self) -> np.ndarray:
        """Axis-aligned bounds of the part, (2, 3)."""
        b = np.stack([p.bounds for p in self.pieces])
        return np.stack([b[:, 0].min(axis=0), b[:, 1].max(axis=0)])


@dataclass(frozen=True, eq=False)
class ObjectInstance:
    """One sampled object resting on z = 0 in its canonical pose, origin at its footprint centre."""

    category: str
    parts: tuple[Part, ...]
    mass: float  # kg
    grasps: tuple[GraspAnnotation, ...]
    footprint_radius: float  # metres: max distance of any vertex from the z axis
    height: float  # metres: top of the object above z = 0

    def __post_init__(self) -> None:
        lo, hi = MASS_RANGE
        if not lo <= self.mass <= hi:
            raise ConfigError(f"{self.category}: mass {self.mass} kg outside [{lo}, {hi}] kg")
        if not self.parts:
            raise ConfigError(f"{self.category}: an instance needs at least one part")
        if not self.grasps:
            raise ConfigError(f"{self.category}: an instance needs at least one grasp annotation")
        names = [p.name for p in self.parts]
        if len(set(names)) != len(names):
            raise ConfigError(f"{self.category}: duplicate part names in {names}")
        part_mass = sum(p.mass for p in self.parts)
        if abs(part_mass - self.mass) > 1e-6 * max(1.0, self.mass):
            raise ConfigError(f"{self.category}: part masses sum to {part_mass}, not {self.mass}")
        for g in self.grasps:
            if g.part not in names:
                raise ConfigError(f"{self.category}: grasp on unknown part {g.part!r}")
        if not (self.footprint_radius > 0.0 and self.height > 0.0):
            raise ConfigError(
                f"{self.category}: footprint_radius {self.footprint_radius} and height "
                f"{self.height} must be > 0"
            )

    def part(self, name: str) -> Part:
        for p in self.parts:
            if p.name == name:
                return p
        raise UnknownObjectError(
            f"{self.category} has no part {name!r}; parts: {[p.name for p in self.parts]}"
        )

    @property
    def part_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parts)

    def grasps_on(self, part: str) -> tuple[GraspAnnotation, ...]:
        return tuple(g for g in self.grasps if g.part == part)

    @property
    def pieces(self) -> tuple[ConvexPiece, ...]:
        return tuple(pc for p in self.parts for pc in p.pieces)

    @property
    def bounds(self) -> np.ndarray:
        """Axis-aligned bounds of the whole object, (2, 3)."""
        b = np.stack([p.bounds for p in self.parts])
        return np.stack([b[:, 0].min(axis=0), b[:, 1].max(axis=0)])
