"""The generator registry and the shape helpers shared by the category modules.

A generator is a function ``(Builder) -> None`` registered under an LVIS-style category name.
It draws every random number from ``builder.rng`` (through ``builder.u`` and
``builder.rgba``) in a fixed order, adds parts and proposes grasps; the builder measures the
proposals and keeps the feasible ones. Category metadata (display names, synonyms, parts,
split, mass range) lives in ``assets/objects/categories.json``, not here.

Conventions: metres; the object rests on z = 0; long objects lie along x; "lying" round bodies
get a flat strip underneath so they cannot roll.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from s2g_bench.errors import ConfigError
from s2g_bench.sim.objects.builder import Builder
from s2g_bench.sim.objects.primitives import (
    LYING_X,
    ConvexPiece,
    capsule_chain,
    circle_polygon,
    hexahedron,
    hull,
    loft_along,
    rounded_rect_polygon,
)

Generator = Callable[[Builder], None]
GENERATORS: dict[str, Generator] = {}
HALF_PI = np.pi / 2.0


def generator(name: str) -> Callable[[Generator], Generator]:
    """Registers ``fn`` as the generator of category ``name``."""

    def register(fn: Generator) -> Generator:
        if name in GENERATORS:
            raise ConfigError(f"category {name!r} registered twice")
        GENERATORS[name] = fn
        return fn

    return register


# ----------------------------------------------------------------------------- bars


def bar_x(
    x0: float,
    x1: float,
    width: float,
    height: float,
    *,
    y: float = 0.0,
    z0: float = 0.0,
    chamfer: float = 0.25,
) -> ConvexPiece:
    """A bar along x with an octagonal section ``width`` (y) by ``height`` (z), bottom at z0."""
    poly = rounded_rect_polygon(width, height, chamfer * min(width, height)) + [0.0, height / 2]
    return loft_along(poly, [x0, x1], [1.0, 1.0], rot=LYING_X, pos=(0.0, y, z0))


def tapered_bar(
    x0: float,
    x1: float,
    w0: float,
    w1: float,
    h0: float,
    h1: float,
    *,
    y: float = 0.0,
    z0: float = 0.0,
) -> ConvexPiece:
    """A box-like bar along x whose width and height vary linearly, flat bottom at ``z0``."""
    c = [[x0, y - w0 / 2, z0], [x1, y - w1 / 2, z0], [x1, y + w1 / 2, z0], [x0, y + w0 / 2, z0]]
    top = [[p[0], p[1], z0 + (h0 if p[0] == x0 else h1)] for p in c]
    return hexahedron(np.array(c + top))


# ----------------------------------------------------------------------------- round bodies


def lying_hull(
    xs: Sequence[float] | np.ndarray,
    radii: Sequence[float] | np.ndarray,
    axis_z: float,
    *,
    y: float = 0.0,
    n: int = 10,
) -> ConvexPiece:
    """The hull of circles (radius ``radii``) about an x axis at height ``axis_z``, cut flat at
    z = 0 so the body cannot roll."""
    circle = circle_polygon(n, phase=np.pi / n)  # (n, 2) in (y, z)
    r = np.asarray(radii, dtype=np.float64)[:, None]
    pts = np.empty((len(xs), n, 3))
    pts[:, :, 0] = np.asarray(xs, dtype=np.float64)[:, None]
    pts[:, :, 1] = y + r * circle[None, :, 0]
    pts[:, :, 2] = np.maximum(axis_z + r * circle[None, :, 1], 0.0)
    return hull(pts.reshape(-1, 3))


def lying_path(
    points: np.ndarray, radii: Sequence[float] | np.ndarray, axis_z: float, n: int = 9
) -> list[ConvexPiece]:
    """A bent lying tube through horizontal ``points`` (K, 2): one flat-bottomed hull per
    segment, each ring perpendicular to the path."""
    pts = np.asarray(points, dtype=np.float64)
    tangent = np.gradient(pts, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
    circle = circle_polygon(n, phase=np.pi / n)
    r = np.asarray(radii, dtype=np.float64)[:, None]
    rings = np.empty((len(pts), n, 3))
    rings[:, :, :2] = pts[:, None, :] + (r * circle[None, :, 0])[..., None] * normal[:, None, :]
    rings[:, :, 2] = np.maximum(axis_z + r * circle[None, :, 1], 0.0)
    return [hull(rings[k : k + 2].reshape(-1, 3)) for k in range(len(pts) - 1)]


def c_handle(
    x0: float,
    z_lo: float,
    z_hi: float,
    reach: float,
    radius: float,
    *,
    side: float = 1.0,
    y: float = 0.0,
    n: int = 6,
) -> list[ConvexPiece]:
    """A C-shaped handle in the xz plane from (x0, z_hi) out to ``x0 + side * reach`` and back
    to (x0, z_lo), as a chain of capsules (mugs, teapots, pitchers)."""
    t = np.linspace(HALF_PI, -HALF_PI, n)
    zc, hz = (z_hi + z_lo) / 2.0, (z_hi - z_lo) / 2.0
    pts = np.stack([x0 + side * reach * np.cos(t), np.full(n, y), zc + hz * np.sin(t)], axis=1)
    return capsule_chain(pts, radius, segments=8)


def c_handle_grasps(
    b: Builder, part: str, x0: float, reach: float, *, side: float = 1.0, y: float = 0.0
) -> None:
    """Proposals across a :func:`c_handle`: on its outer bar and along its top."""
    for f in (1.0, 0.8, 0.55):
        b.grasp(part, x0 + side * reach * f, y, HALF_PI)


def around(
    b: Builder,
    part: str,
    n: int = 3,
    *,
    x: float = 0.0,
    y: float = 0.0,
    z: float | None = None,
    phase: float = 0.0,
) -> None:
    """``n`` proposals at (x, y) closing along evenly spread directions (round bodies)."""
    for k in range(n):
        b.grasp(part, x, y, phase + np.pi * k / n, z=z)


def across_x(b: Builder, part: str, length: float, n: int = 3, **kw) -> None:
    """``n`` proposals closing along y over the middle 60 % of a part lying along x."""
    b.grasps_along(part, (-0.3 * length, 0.0), (0.3 * length, 0.0), n, **kw)
