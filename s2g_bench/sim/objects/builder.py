"""Assembles parts into an :class:`ObjectInstance` and turns grasp candidates into annotations.

A generator adds parts (convex pieces with a material and colour) and proposes grasps as a
point, a closing direction and optionally a closing height. :meth:`Builder.build` recentres the
object, then measures each proposal on the geometry by intersecting lines with the pieces' face
planes and keeps the feasible ones:

- the jaws close at ``center`` along ``axis``; ``width`` is the object's extent along that line:
  the run of material holding the centre, or, when the centre lies in a gap (a mug's inside),
  from the far side of the nearest material on one side to that on the other;
- 0.8 cm <= width <= 7 cm and the part's top ``top_z`` >= 1.8 cm;
- the jaws have room: at each jaw (beside the contacts, across the pad's width) nothing rises
  above the bottom of the jaw rectangle;
- the palm has room: nothing between the jaws is more than ``PALM_REACH`` above the centre.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from s2g_bench.errors import ConfigError, UnknownObjectError
from s2g_bench.sim.objects.instance import GraspAnnotation, ObjectInstance, Part
from s2g_bench.sim.objects.materials import MATERIALS, PALETTES
from s2g_bench.sim.objects.primitives import ConvexPiece

WIDTH_RANGE = (0.008, 0.070)  # metres, part extent the jaws close on (max opening 0.09)
MIN_TOP_Z = 0.018  # metres, part top above the table
JAW_HEIGHT = 0.020  # metres, grasp-rectangle height (the pads' vertical reach)
JAW_OFFSET = 0.008  # metres, jaw centre beyond the contact while closing
PAD_HALF_WIDTH = 0.009  # metres, half the pads' width across the closing axis
PALM_REACH = 0.060  # metres, deepest closing point below the tallest thing between the jaws
DEFAULT_DEPTH = 0.012  # metres, closing height below a part's top
_MERGE_TOL = 1e-4  # metres: pieces closer than this along a line count as touching


@dataclass(frozen=True)
class _Candidate:
    part: str
    x: float
    y: float
    angle: float  # radians, closing axis yaw
    z: float | None  # closing height, or None: ``depth`` below the part's top
    depth: float


class Builder:
    """Collects the parts and grasp proposals of one instance; see the module docstring."""

    def __init__(self, category: str, rng: np.random.Generator) -> None:
        self.category = category
        self.rng = rng
        self._parts: dict[str, tuple[list[ConvexPiece], str, np.ndarray]] = {}
        self._candidates: list[_Candidate] = []

    @property
    def part_names(self) -> tuple[str, ...]:
        return tuple(self._parts)

    def u(self, lo: float, hi: float) -> float:
        """A uniform draw in [lo, hi) from the instance's generator."""
        return float(self.rng.uniform(lo, hi))

    def rgba(self, palette: str, jitter: float = 0.05) -> np.ndarray:
        """A colour from ``palette`` with a small per-channel jitter, as RGBA."""
        colours = PALETTES[palette]
        base = np.array(colours[int(self.rng.integers(len(colours)))])
        rgb = np.clip(base + self.rng.uniform(-jitter, jitter, 3), 0.0, 1.0)
        return np.append(rgb, 1.0)

    def add(
        self,
        part: str,
        pieces: ConvexPiece | list[ConvexPiece],
        material: str,
        rgba: np.ndarray | str,
    ) -> None:
        """Adds pieces to ``part`` (created on first use; later calls keep its look)."""
        if material not in MATERIALS:
            raise ConfigError(f"unknown material {material!r}; known: {sorted(MATERIALS)}")
        new = [pieces] if isinstance(pieces, ConvexPiece) else list(pieces)
        if part in self._parts:
            self._parts[part][0].extend(new)
        else:
            colour = self.rgba(rgba) if isinstance(rgba, str) else np.asarray(rgba, float)
            self._parts[part] = (new, material, colour)

    def grasp(
        self,
        part: str,
        x: float,
        y: float,
        angle: float,
        z: float | None = None,
        depth: float = DEFAULT_DEPTH,
    ) -> None:
        """Proposes closing along yaw ``angle`` at (x, y), at height ``z`` or ``depth`` below
        the part's top there."""
        self._candidates.append(_Candidate(part, float(x), float(y), float(angle), z, depth))

    def grasps_along(
        self, part: str, p0: tuple[float, float], p1: tuple[float, float], n: int, **kw
    ) -> None:
        """``n`` proposals evenly spaced from ``p0`` to ``p1``, closing across the segment."""
        (x0, y0), (x1, y1) = p0, p1
        angle = float(np.arctan2(y1 - y0, x1 - x0)) + np.pi / 2
        for f in np.linspace(0.0, 1.0, n):
            self.grasp(part, x0 + f * (x1 - x0), y0 + f * (y1 - y0), angle, **kw)

    def grasps_around(
        self, part: str, radius: float, n: int, center: tuple[float, float] = (0.0, 0.0), **kw
    ) -> None:
        """``n`` proposals on a circle, closing radially (rims, walls)."""
        phase = self.u(0.0, 2.0 * np.pi / n)
        for t in phase + 2.0 * np.pi * np.arange(n) / n:
            x, y = center[0] + radius * np.cos(t), center[1] + radius * np.sin(t)
            self.grasp(part, x, y, float(t), **kw)

    # ------------------------------------------------------------------------------ build

    def build(self, mass: float) -> ObjectInstance:
        """Recentres the object, measures the grasp proposals and splits ``mass`` (kg)."""
        names = list(self._parts)
        stray = {c.part for c in self._candidates} - set(names)
        if stray:
            raise UnknownObjectError(f"{self.category}: grasps proposed on missing parts {stray}")
        pieces = [pc for n in names for pc in self._parts[n][0]]
        owner = np.repeat(np.arange(len(names)), [len(self._parts[n][0]) for n in names])
        lo = np.min([pc.bounds[0] for pc in pieces], axis=0)
        hi = np.max([pc.bounds[1] for pc in pieces], axis=0)
        shift = np.array([-(lo[0] + hi[0]) / 2.0, -(lo[1] + hi[1]) / 2.0, -lo[2]])
        pieces = [pc.shifted(shift) for pc in pieces]
        grasps = _measure(self._candidates, pieces, owner, names, shift)
        dens = np.array([MATERIALS[self._parts[n][1]][0] for n in names])[owner]
        weight = dens * np.array([pc.volume for pc in pieces])
        piece_mass = mass * weight / weight.sum()
        parts, start = [], 0
        for n in names:
            k = len(self._parts[n][0])
            _, material, rgba = self._parts[n]
            parts.append(
                Part(
                    n,
                    tuple(pieces[start : start + k]),
                    rgba,
                    MATERIALS[material][1],
                    float(piece_mass[start : start + k].sum()),
                    material,
                )
            )
            start += k
        verts = np.concatenate([pc.vertices for pc in pieces])
        return ObjectInstance(
            category=self.category,
            parts=tuple(parts),
            mass=float(sum(p.mass for p in parts)),
            grasps=tuple(grasps),
            footprint_radius=float(np.sqrt((verts[:, :2] ** 2).sum(axis=1).max())),
            height=float(verts[:, 2].max()),
        )


# ---------------------------------------------------------------------------------- geometry


def plane_stack(pieces: list[ConvexPiece]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All pieces' face planes stacked: normals (M, 3), offsets (M,), each piece's first row."""
    normals = np.concatenate([pc.planes[0] for pc in pieces])
    offsets = np.concatenate([pc.planes[1] for pc in pieces])
    starts = np.cumsum([0] + [len(pc.faces) for pc in pieces[:-1]])
    return normals, offsets, starts


def line_intervals(
    stack: tuple[np.ndarray, np.ndarray, np.ndarray], points: np.ndarray, dirs: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Parameter intervals [lo, hi] where lines ``points + t * dirs`` cross each piece of a
    :func:`plane_stack`. Returns two (L, P) arrays; lo > hi where a line misses a piece."""
    normals, offsets, starts = stack
    nd = dirs @ normals.T  # (L, M)
    num = offsets[None, :] - points @ normals.T
    par = np.abs(nd) <= 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = num / np.where(par, 1.0, nd)
    ub = np.where(nd > 1e-12, ratio, np.inf)
    lb = np.where(nd < -1e-12, ratio, np.where(par & (num < -1e-12), np.inf, -np.inf))
    return np.maximum.reduceat(lb, starts, axis=1), np.minimum.reduceat(ub, starts, axis=1)


def merged(lo: np.ndarray, hi: np.ndarray, mask: np.ndarray | None = None) -> list[list[float]]:
    """Sorted union of the non-empty intervals [lo_i, hi_i] (where ``mask``), touching ones
    joined."""
    keep = hi > lo + 1e-9 if mask is None else mask & (hi > lo + 1e-9)
    out: list[list[float]] = []
    for a, b in sorted(zip(lo[keep].tolist(), hi[keep].tolist(), strict=True)):
        if out and a <= out[-1][1] + _MERGE_TOL:
            out[-1][1] = max(out[-1][1], b)
        else:
            out.append([a, b])
    return out


def closing_span(runs: list[list[float]]) -> tuple[float, float, bool] | None:
    """What jaws closing on t = 0 enclose: the run holding 0 (solid), else the nearest run on
    each side (hollow); None when one side is empty."""
    for a, b in runs:
        if a <= 0.0 <= b:
            return a, b, True
    left = [r for r in runs if r[1] < 0.0]
    right = [r for r in runs if r[0] > 0.0]
    if not left or not right:
        return None
    return left[-1][0], right[0][1], False


def _measure(
    cands: list[_Candidate],
    pieces: list[ConvexPiece],
    owner: np.ndarray,
    names: list[str],
    shift: np.ndarray,
) -> list[GraspAnnotation]:
    if not cands:
        return []
    up = np.array([0.0, 0.0, 1.0])
    stack = plane_stack(pieces)
    xy = np.array([[c.x + shift[0], c.y + shift[1]] for c in cands])
    part_mask = [owner == names.index(c.part) for c in cands]
    # 1. closing height: given, or ``depth`` below the part's top at (x, y).
    pts = np.column_stack([xy, np.zeros(len(cands))])
    vlo, vhi = line_intervals(stack, pts, np.tile(up, (len(cands), 1)))
    cz = np.full(len(cands), np.nan)
    for i, c in enumerate(cands):
        if c.z is not None:
            cz[i] = c.z + shift[2]
        else:
            runs = merged(vlo[i], vhi[i], part_mask[i])
            if runs:
                bottom, top = runs[-1]
                cz[i] = top - min(c.depth, 0.5 * (top - bottom))
    ok = np.flatnonzero(np.isfinite(cz))
    if len(ok) == 0:
        return []
    # 2. the span the jaws close on, along each closing axis.
    axes = np.array([[np.cos(cands[i].angle), np.sin(cands[i].angle), 0.0] for i in ok])
    centers = np.column_stack([xy[ok], cz[ok]])
    hlo, hhi = line_intervals(stack, centers, axes)
    spans = []
    for j, i in enumerate(ok.tolist()):
        span = closing_span(merged(hlo[j], hhi[j]))
        on_part = span is not None and merged(
            np.maximum(hlo[j], span[0]), np.minimum(hhi[j], span[1]), part_mask[i]
        )
        spans.append(span if on_part else None)
    # 3. vertical probes: part top, jaw clearance, palm clearance.
    probes, index = [], []
    for j, span in enumerate(spans):
        if span is None:
            continue
        a, b, _ = span
        c = centers[j] + axes[j] * (a + b) / 2.0
        w, ax = b - a, axes[j]
        perp = np.array([-ax[1], ax[0], 0.0])
        jaw = [
            c + s * ax * (w / 2 + JAW_OFFSET) + q * perp * PAD_HALF_WIDTH
            for s in (-1, 1)
            for q in (-1, 0, 1)
        ]
        inside = [c, c - ax * (w / 2 - 0.002), c + ax * (w / 2 - 0.002)]
        probes += inside + jaw
        index.append((j, c, w))
    if not probes:
        return []
    P = np.array(probes)
    P[:, 2] = 0.0
    plo, phi = line_intervals(stack, P, np.tile(up, (len(P), 1)))
    inside_piece = phi > plo + 1e-9  # (9K, P)
    obj_top = np.where(inside_piece, phi, -np.inf).max(axis=1).reshape(-1, 9)
    masks = np.repeat(np.stack([part_mask[ok[j]] for j, _, _ in index]), 9, axis=0)
    part_top = np.where(inside_piece & masks, phi, -np.inf).max(axis=1).reshape(-1, 9)
    out = []
    for k, (j, c, w) in enumerate(index):
        i = ok[j]
        span = spans[j]
        assert span is not None  # index holds only the candidates with a span
        top_z = float(part_top[k, 0] if span[2] else part_top[k, 1:3].max())
        jaw_top, palm_top = obj_top[k, 3:].max(), obj_top[k, :3].max()
        feasible = (
            WIDTH_RANGE[0] <= w <= WIDTH_RANGE[1]
            and top_z >= max(MIN_TOP_Z, c[2])
            and c[2] >= JAW_HEIGHT / 2 - 0.001
            and jaw_top <= c[2] - JAW_HEIGHT / 2 + 0.002
            and palm_top <= c[2] + PALM_REACH
        )
        if feasible:
            out.append(GraspAnnotation(cands[i].part, c, axes[j], float(w), JAW_HEIGHT, top_z))
    return out
