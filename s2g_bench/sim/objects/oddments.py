"""Oddments: seeded objects of no category, for training scenes only.

Every object of a training scene belongs to a seen category whose name the teacher learns, so
training never shows it an object that no known word claims, which is what an unseen category's
object is at test time (benchmarks/TEACHER-EXPERIMENTS.md, "Where the missed unseen grasps go").
An oddment is a random assembly, from the same convex pieces, palettes and materials as the
categories, of a body (an upright prism or cone of 4 to 16 sides, a lying bar, a squat ellipsoid
or a box) and, half the time, a second piece (a knob on top, an arm out to one side, or a block
stacked off centre), so no two look alike and none is a kind. The data generator names each one
by a word that names nothing in the benchmark (:func:`s2g_bench.data.generate`'s ``oddments``).

Parts are ``body`` and ``attachment``; grasps are proposed as the categories propose theirs and
measured by :class:`~s2g_bench.sim.objects.builder.Builder`.
"""

from __future__ import annotations

import numpy as np

from s2g_bench.sim.objects.builder import Builder
from s2g_bench.sim.objects.categories import around, bar_x
from s2g_bench.sim.objects.instance import ObjectInstance
from s2g_bench.sim.objects.primitives import box, capsule, ellipsoid, frustum

ODDMENT = "oddment"  # the category name an oddment's instance carries
MASS_RANGE_G = (60.0, 300.0)
_LOOKS = (  # (material, palette)
    ("plastic", "plastic"),
    ("ceramic", "ceramic"),
    ("wood", "wood"),
    ("metal", "metal"),
    ("rubber", "grip"),
    ("plastic", "dark"),
    ("cardboard", "cardboard"),
)


def _look(b: Builder) -> tuple[str, np.ndarray]:
    material, palette = _LOOKS[int(b.rng.integers(len(_LOOKS)))]
    return material, b.rgba(palette, 0.08)


def _body(b: Builder) -> tuple[float, float, float]:
    """Adds the body; returns its half extents along x and y and its height, metres."""
    material, colour = _look(b)
    kind = int(b.rng.integers(4))
    if kind == 0:  # upright prism or cone
        sides = int(b.rng.choice([4, 5, 6, 8, 16]))
        r0, r1, h = b.u(0.015, 0.034), b.u(0.012, 0.034), b.u(0.03, 0.12)
        b.add("body", frustum(r0, r1, 0.0, h, sides), material, colour)
        around(b, "body", 3, phase=b.u(0.0, np.pi))
        r = max(r0, r1)
        return r, r, h
    if kind == 1:  # lying bar
        length, w, h = b.u(0.08, 0.2), b.u(0.015, 0.04), b.u(0.02, 0.05)
        b.add("body", bar_x(-length / 2, length / 2, w, h), material, colour)
        b.grasps_along("body", (-0.3 * length, 0.0), (0.3 * length, 0.0), 3)
        return length / 2, w / 2, h
    if kind == 2:  # squat ellipsoid
        rx, ry, rz = b.u(0.02, 0.045), b.u(0.018, 0.035), b.u(0.018, 0.04)
        cut = b.u(-0.7, -0.3)
        piece = ellipsoid((rx, ry, rz), (0.0, 0.0, -cut * rz), cut_bottom=cut)
        b.add("body", piece, material, colour)
        b.grasp("body", 0.0, 0.0, np.pi / 2)
        b.grasp("body", 0.0, 0.0, 0.0)
        return rx, ry, rz * (1 - cut)
    sx, sy, h = b.u(0.02, 0.06), b.u(0.02, 0.06), b.u(0.025, 0.1)  # box
    b.add("body", box((sx, sy, h), (0.0, 0.0, h / 2)), material, colour)
    b.grasp("body", 0.0, 0.0, 0.0)
    b.grasp("body", 0.0, 0.0, np.pi / 2)
    return sx / 2, sy / 2, h


def _attachment(b: Builder, half_x: float, half_y: float, height: float) -> None:
    material, colour = _look(b)
    kind = int(b.rng.integers(3))
    if kind == 0:  # knob on top
        r, h = b.u(0.006, max(0.007, min(0.02, half_x, half_y))), b.u(0.01, 0.03)
        b.add("attachment", frustum(r, r * b.u(0.6, 1.0), height, height + h, 12), material, colour)
        b.grasp("attachment", 0.0, 0.0, b.u(0.0, np.pi))
    elif kind == 1:  # arm out to one side along x
        r, reach = b.u(0.006, 0.012), b.u(0.04, 0.09)
        z = b.u(min(0.02, height / 2), max(0.02, height * 0.8))
        b.add(
            "attachment",
            capsule((half_x * 0.5, 0.0, z), (half_x + reach, 0.0, z), r),
            material,
            colour,
        )
        b.grasps_along(
            "attachment", (half_x + 0.3 * reach, 0.0), (half_x + 0.8 * reach, 0.0), 3, z=z
        )
    else:  # block stacked off centre
        sx, sy, h = b.u(0.015, 0.04), b.u(0.015, 0.04), b.u(0.015, 0.04)
        dx = b.u(-0.5, 0.5) * half_x
        b.add("attachment", box((sx, sy, h), (dx, 0.0, height + h / 2)), material, colour)
        b.grasp("attachment", dx, 0.0, 0.0)
        b.grasp("attachment", dx, 0.0, np.pi / 2)


def sample_oddment(rng: np.random.Generator) -> ObjectInstance:
    """A new oddment (category :data:`ODDMENT`); the same ``rng`` state gives the same one."""
    b = Builder(ODDMENT, rng)
    half_x, half_y, height = _body(b)
    if rng.random() < 0.5:
        _attachment(b, half_x, half_y, height)
    return b.build(float(rng.uniform(*MASS_RANGE_G)) / 1000.0)
