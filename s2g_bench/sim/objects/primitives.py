"""Convex pieces and the primitive shapes objects are built from.

MuJoCo collides with the convex hull of each mesh geom, so every object is a union of closed
convex pieces. The builders here make those pieces directly with numpy (a ``trimesh.creation``
cylinder costs ~0.2 ms, a piece here ~15 us), which keeps a whole object under a millisecond or
two. Most shapes are *lofts*: a stack of convex rings joined by quads, which is convex whenever
the rings are scaled copies of one convex polygon under a concave scale profile (cylinders,
frusta, ellipsoids, capsules, flat-bottomed lying bodies). Anything else goes through
:func:`hull` (qhull, ~50 us).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from scipy.spatial import ConvexHull

from s2g_bench.errors import ConfigError


@dataclass(frozen=True, eq=False)
class ConvexPiece:
    """A closed convex triangle mesh with outward faces, in the object frame."""

    vertices: np.ndarray  # (V, 3) float64, metres
    faces: np.ndarray  # (F, 3) int32, counter-clockwise seen from outside

    def __post_init__(self) -> None:
        v = np.asarray(self.vertices, dtype=np.float64)
        f = np.asarray(self.faces, dtype=np.int32)
        if v.ndim != 2 or v.shape[1] != 3 or len(v) < 4:
            raise ConfigError(f"piece vertices must be (V>=4, 3), got {v.shape}")
        if f.ndim != 2 or f.shape[1] != 3 or len(f) < 4:
            raise ConfigError(f"piece faces must be (F>=4, 3), got {f.shape}")
        v.setflags(write=False)
        f.setflags(write=False)
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "faces", f)

    @cached_property
    def volume(self) -> float:
        """Enclosed volume in m^3 (divergence theorem over the outward faces)."""
        a, b, c = (self.vertices[self.faces[:, k]] for k in range(3))
        return float(np.einsum("ij,ij->i", a, _cross(b, c)).sum() / 6.0)

    @cached_property
    def planes(self) -> tuple[np.ndarray, np.ndarray]:
        """Face planes ``n . x <= d``: unit normals (F, 3) and offsets (F,)."""
        a, b, c = (self.vertices[self.faces[:, k]] for k in range(3))
        n = _cross(b - a, c - a)
        n /= np.maximum(np.sqrt(np.einsum("ij,ij->i", n, n)), 1e-15)[:, None]
        return n, np.einsum("ij,ij->i", n, a)

    @cached_property
    def bounds(self) -> np.ndarray:
        """Axis-aligned bounds, (2, 3): min row, max row."""
        return np.stack([self.vertices.min(axis=0), self.vertices.max(axis=0)])

    def shifted(self, offset: np.ndarray) -> ConvexPiece:
        """The piece translated by ``offset`` (3,), keeping cached volume and normals."""
        out = ConvexPiece(self.vertices + offset, self.faces)
        if "volume" in self.__dict__:
            out.__dict__["volume"] = self.volume
        if "planes" in self.__dict__:
            n, d = self.planes
            out.__dict__["planes"] = (n, d + n @ offset)
        return out

    def to_trimesh(self):  # -> trimesh.Trimesh (imported lazily; only tests and tools need it)
        import trimesh

        return trimesh.Trimesh(self.vertices.copy(), self.faces.copy(), process=False)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (N, 3) arrays (np.cross is ~5x slower on small inputs)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


# ----------------------------------------------------------------------------- rotations


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def frame_z(direction: Sequence[float] | np.ndarray) -> np.ndarray:
    """A proper rotation whose third column is ``direction`` normalised."""
    zx, zy, zz = (float(c) for c in direction)
    norm = math.sqrt(zx * zx + zy * zy + zz * zz)
    zx, zy, zz = zx / norm, zy / norm, zz / norm
    hx, hy = (1.0, 0.0) if abs(zx) < 0.9 else (0.0, 1.0)
    xx, xy, xz = hy * zz, -hx * zz, hx * zy - hy * zx  # helper x z
    norm = math.sqrt(xx * xx + xy * xy + xz * xz)
    xx, xy, xz = xx / norm, xy / norm, xz / norm
    yx, yy, yz = zy * xz - zz * xy, zz * xx - zx * xz, zx * xy - zy * xx  # z x x
    return np.array([[xx, yx, zx], [xy, yy, zy], [xz, yz, zz]])


# Local loft frame (a, b, t) -> object frame for bodies lying along x with b pointing up.
LYING_X = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


# ----------------------------------------------------------------------------- core builders


def _oriented(vertices: np.ndarray, faces: np.ndarray) -> ConvexPiece:
    """Flips faces so their normals point away from the centroid (valid for convex shapes)."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    n = _cross(b - a, c - a)
    out = np.einsum("ij,ij->i", n, (a + b + c) / 3.0 - vertices.mean(axis=0)) < 0.0
    faces = faces.copy()
    faces[out] = faces[out][:, ::-1]
    return ConvexPiece(vertices, faces)


@lru_cache(maxsize=512)
def _loft_faces(n: int, k: int, apex0: bool, apex1: bool) -> np.ndarray:
    """Outward faces of a loft of ``k`` rings of ``n`` vertices (counter-clockwise polygon,
    increasing t, proper frame). Vertex order: [apex0] rings [apex1] [cap0] [cap1]."""
    j = np.arange(n)
    j1 = (j + 1) % n
    off = int(apex0)
    nxt = off + k * n
    faces = []
    for r in range(k - 1):
        a, b = off + r * n, off + (r + 1) * n
        faces += [np.stack([a + j, a + j1, b + j1], 1), np.stack([a + j, b + j1, b + j], 1)]
    top_apex = nxt if apex1 else -1
    nxt += int(apex1)
    last = off + (k - 1) * n
    bottom = 0 if apex0 else nxt
    nxt += int(not apex0)
    top = top_apex if apex1 else nxt
    faces.append(np.stack([off + j1, off + j, np.full(n, bottom)], 1))
    faces.append(np.stack([last + j, last + j1, np.full(n, top)], 1))
    out = np.concatenate(faces).astype(np.int32)
    out.setflags(write=False)
    return out


def hull(points: np.ndarray) -> ConvexPiece:
    """The convex hull of a point set (qhull), as a piece."""
    pts = np.asarray(points, dtype=np.float64)
    h = ConvexHull(pts)
    remap = np.full(len(pts), -1, dtype=np.int64)
    remap[h.vertices] = np.arange(len(h.vertices))
    return _oriented(pts[h.vertices], remap[h.simplices].astype(np.int32))


def _apply(
    points: np.ndarray, rot: np.ndarray | None, pos: Sequence[float] | np.ndarray
) -> np.ndarray:
    out = points if rot is None else points @ np.asarray(rot).T
    return out + np.asarray(pos, dtype=np.float64)


# ----------------------------------------------------------------------------- 2-D polygons


@lru_cache(maxsize=64)
def _unit_circle(n: int, phase: float) -> np.ndarray:
    t = phase + 2.0 * np.pi * np.arange(n) / n
    out = np.stack([np.cos(t), np.sin(t)], axis=1)
    out.setflags(write=False)
    return out


def circle_polygon(n: int, rx: float = 1.0, ry: float = 1.0, phase: float = 0.0) -> np.ndarray:
    """A counter-clockwise regular n-gon inscribed in an ellipse about the origin, (n, 2)."""
    unit = _unit_circle(n, phase)
    return unit if rx == 1.0 and ry == 1.0 else unit * np.array([rx, ry])


def flat_bottom_polygon(n: int, cut: float = 0.7) -> np.ndarray:
    """A unit circle cut by a chord at depth ``cut`` below its centre, origin at the chord's
    middle: scaling it about the origin keeps the flat side on b = 0. Height ``1 + cut``."""
    t0 = -np.arcsin(cut)
    t = np.linspace(t0, np.pi - t0, n)
    return np.stack([np.cos(t), np.sin(t) + cut], axis=1)


def rounded_rect_polygon(width: float, height: float, chamfer: float) -> np.ndarray:
    """An octagon: a width x height rectangle (centred) with its corners cut by ``chamfer``."""
    w, h, c = width / 2.0, height / 2.0, min(chamfer, 0.49 * min(width, height))
    return np.array(
        [
            [w, -h + c],
            [w, h - c],
            [w - c, h],
            [-w + c, h],
            [-w, h - c],
            [-w, -h + c],
            [-w + c, -h],
            [w - c, -h],
        ]
    )


# ----------------------------------------------------------------------------- shapes


def loft_along(
    polygon: np.ndarray,
    ts: Sequence[float] | np.ndarray,
    scales: Sequence[float] | np.ndarray,
    *,
    rot: np.ndarray | None = None,
    pos: Sequence[float] | np.ndarray = (0.0, 0.0, 0.0),
) -> ConvexPiece:
    """Rings ``(s * polygon, t)`` in a local (a, b, t) frame mapped by ``rot`` and ``pos``.

    ``polygon`` must be counter-clockwise. Convex when ``polygon`` is convex and contains the
    origin and ``scales`` is concave in ``ts``; a zero scale (only at either end) gives an apex.
    End rings are closed with a fan around their centroid.
    """
    poly = np.asarray(polygon, dtype=np.float64)
    t = np.asarray(ts, dtype=np.float64)
    s = np.asarray(scales, dtype=np.float64)
    apex0, apex1 = bool(s[0] <= 1e-9), bool(s[-1] <= 1e-9)
    mid = slice(int(apex0), len(s) - int(apex1))
    n, k = len(poly), len(s) - int(apex0) - int(apex1)
    rings = np.empty((k, n, 3))
    rings[:, :, :2] = s[mid, None, None] * poly[None]
    rings[:, :, 2] = t[mid, None]
    parts = [rings.reshape(-1, 3)]
    if apex0:
        parts.insert(0, np.array([[0.0, 0.0, t[0]]]))
    if apex1:
        parts.append(np.array([[0.0, 0.0, t[-1]]]))
    if not apex0:
        parts.append(rings[0].sum(axis=0, keepdims=True) / n)
    if not apex1:
        parts.append(rings[-1].sum(axis=0, keepdims=True) / n)
    verts = _apply(np.concatenate(parts), rot, pos)
    faces = _loft_faces(n, k, apex0, apex1)
    sign = (t[-1] - t[0]) * (1.0 if rot is None else np.linalg.det(rot))
    return ConvexPiece(verts, faces if sign > 0 else faces[:, ::-1])


def frustum(
    r0: float,
    r1: float,
    z0: float,
    z1: float,
    segments: int = 16,
    *,
    scale: tuple[float, float] = (1.0, 1.0),
    rot: np.ndarray | None = None,
    pos: Sequence[float] = (0.0, 0.0, 0.0),
) -> ConvexPiece:
    """A (possibly elliptic) truncated cone along local z from ``z0`` (radius ``r0``) to ``z1``."""
    poly = circle_polygon(segments, scale[0], scale[1])
    return loft_along(poly, [z0, z1], [r0, r1], rot=rot, pos=pos)


def cylinder(radius: float, z0: float, z1: float, segments: int = 16, **kw) -> ConvexPiece:
    return frustum(radius, radius, z0, z1, segments, **kw)


def revolve(
    radii: Sequence[float],
    heights: Sequence[float],
    segments: int = 16,
    **kw,
) -> ConvexPiece:
    """A body of revolution about local z from a concave radius profile."""
    poly = circle_polygon(segments, *kw.pop("scale", (1.0, 1.0)))
    return loft_along(poly, heights, radii, **kw)


def ellipsoid(
    radii: Sequence[float],
    center: Sequence[float] = (0.0, 0.0, 0.0),
    segments: int = 14,
    rings: int = 7,
    *,
    cut_bottom: float | None = None,
    cut_top: float | None = None,
    rot: np.ndarray | None = None,
) -> ConvexPiece:
    """An ellipsoid, optionally cut flat below ``cut_bottom`` / above ``cut_top`` (in units of
    the z radius, -1..1)."""
    lo = -np.pi / 2 if cut_bottom is None else np.arcsin(np.clip(cut_bottom, -1, 1))
    hi = np.pi / 2 if cut_top is None else np.arcsin(np.clip(cut_top, -1, 1))
    phi = np.linspace(lo, hi, rings)
    r = np.cos(phi)
    r[np.isclose(np.abs(phi), np.pi / 2)] = 0.0
    piece = loft_along(circle_polygon(segments, radii[0], radii[1]), np.sin(phi) * radii[2], r)
    return ConvexPiece(_apply(piece.vertices, rot, center), piece.faces)


@lru_cache(maxsize=32)
def _capsule_profile(segments: int, cap_rings: int) -> tuple[np.ndarray, ...]:
    phi = np.linspace(0.0, np.pi / 2, cap_rings + 1)
    sin, cos = np.sin(phi), np.cos(phi)
    sign = np.concatenate([-np.ones(cap_rings + 1), np.ones(cap_rings + 1)])
    ts = np.concatenate([-sin[::-1], sin])  # in radii, added to +-half length
    ss = np.concatenate([cos[::-1], cos])
    ss[[0, -1]] = 0.0
    for arr in (sign, ts, ss):
        arr.setflags(write=False)
    return circle_polygon(segments), sign, ts, ss


def capsule(
    p0: Sequence[float], p1: Sequence[float], radius: float, segments: int = 10, cap_rings: int = 3
) -> ConvexPiece:
    """A capsule (cylinder with hemispherical ends) from ``p0`` to ``p1``."""
    a, b = np.asarray(p0, dtype=np.float64), np.asarray(p1, dtype=np.float64)
    d = b - a
    half = math.sqrt(float(d @ d)) / 2.0
    poly, sign, ts, ss = _capsule_profile(segments, cap_rings)
    rot = frame_z(d) if half > 1e-9 else None
    return loft_along(poly, sign * half + radius * ts, radius * ss, rot=rot, pos=(a + b) / 2.0)


def capsule_chain(points: np.ndarray, radius: float, segments: int = 10) -> list[ConvexPiece]:
    """Capsules joining consecutive points: a bent tube (handles, headbands, rims)."""
    pts = np.asarray(points, dtype=np.float64)
    return [capsule(pts[i], pts[i + 1], radius, segments) for i in range(len(pts) - 1)]


def box(
    size: Sequence[float],
    center: Sequence[float] = (0.0, 0.0, 0.0),
    rot: np.ndarray | None = None,
) -> ConvexPiece:
    """A box of full extents ``size`` centred on ``center``."""
    corners = _UNIT_BOX * (np.asarray(size, dtype=np.float64) / 2.0)
    return ConvexPiece(_apply(corners, rot, center), _HEX_FACES)


_UNIT_BOX = np.array(
    [
        [-1, -1, -1],
        [1, -1, -1],
        [1, 1, -1],
        [-1, 1, -1],
        [-1, -1, 1],
        [1, -1, 1],
        [1, 1, 1],
        [-1, 1, 1],
    ],
    dtype=np.float64,
)
# Outward faces for corners ordered as a counter-clockwise bottom quad, then the top quad.
_HEX_FACES = np.array(
    [
        [0, 2, 1],
        [0, 3, 2],
        [4, 5, 6],
        [4, 6, 7],
        [0, 1, 5],
        [0, 5, 4],
        [1, 2, 6],
        [1, 6, 5],
        [2, 3, 7],
        [2, 7, 6],
        [3, 0, 4],
        [3, 4, 7],
    ],
    dtype=np.int32,
)
_HEX_FACES.setflags(write=False)


def hexahedron(corners: np.ndarray) -> ConvexPiece:
    """Eight corners of a convex hexahedron, a bottom quad then the top quad in the same
    rotational order (either sense), as a piece."""
    piece = ConvexPiece(np.asarray(corners, dtype=np.float64).reshape(8, 3), _HEX_FACES)
    return piece if piece.volume > 0 else ConvexPiece(piece.vertices, _HEX_FACES[:, ::-1])


def prism(polygon: np.ndarray, z0: float, z1: float) -> ConvexPiece:
    """A convex polygon (N, 2) in the xy plane extruded from ``z0`` to ``z1``."""
    return loft_along(polygon, [z0, z1], [1.0, 1.0])


def wall(
    bottom: tuple[float, float],
    top: tuple[float, float],
    z0: float,
    z1: float,
    segments: int = 12,
    arc: tuple[float, float] = (0.0, 2.0 * np.pi),
    center: Sequence[float] = (0.0, 0.0),
) -> list[ConvexPiece]:
    """A (possibly tapered) tube wall about the z axis as ``segments`` convex hexahedra.

    ``bottom`` and ``top`` are the (inner, outer) radii at ``z0`` and ``z1``; ``arc`` (radians,
    increasing) limits the wall to part of the circle.
    """
    t = np.linspace(arc[0], arc[1], segments + 1)
    cs = np.stack([np.cos(t), np.sin(t)], axis=1)  # (S+1, 2)
    corners = np.empty((segments, 8, 3))
    for half, ((ri, ro), z) in enumerate(((bottom, z0), (top, z1))):
        q = 4 * half
        for c, (r, step) in enumerate(((ri, 0), (ro, 0), (ro, 1), (ri, 1))):
            corners[:, q + c, :2] = r * cs[step : step + segments]
        corners[:, q : q + 4, 2] = z
    corners[:, :, 0] += center[0]
    corners[:, :, 1] += center[1]
    return [ConvexPiece(c, _HEX_FACES) for c in corners]


def torus(
    major: float, minor: float, z: float, n: int = 12, center: Sequence[float] = (0.0, 0.0)
) -> list[ConvexPiece]:
    """A horizontal torus as a closed ring of ``n`` capsules (rims, rolled lips)."""
    t = 2.0 * np.pi * np.arange(n + 1) / n
    pts = np.stack(
        [center[0] + major * np.cos(t), center[1] + major * np.sin(t), np.full(n + 1, z)], axis=1
    )
    return capsule_chain(pts, minor, segments=8)
