"""Stationery and office items: pens, markers, books, boxes, staplers and tape."""

from __future__ import annotations

import numpy as np

from s2g_bench.sim.objects.builder import Builder
from s2g_bench.sim.objects.categories import (
    HALF_PI,
    across_x,
    bar_x,
    generator,
    lying_hull,
    tapered_bar,
)
from s2g_bench.sim.objects.primitives import (
    LYING_X,
    box,
    circle_polygon,
    cylinder,
    loft_along,
    rot_x,
    wall,
)


@generator("pen")
def pen(b: Builder) -> None:
    lb, d = b.u(0.09, 0.11), b.u(0.018, 0.02)
    hexagon = circle_polygon(6, d / np.sqrt(3), d / np.sqrt(3))
    b.add(
        "body",
        loft_along(hexagon, [0.0, lb], [1.0, 1.0], rot=LYING_X, pos=(0, 0, d / 2)),
        "plastic",
        "plastic",
    )
    dc, lc = 1.1 * d, b.u(0.035, 0.045)
    cap = b.rgba("plastic")
    b.add(
        "cap",
        loft_along(
            hexagon * 1.1,
            [lb - 0.012, lb + lc - 0.006, lb + lc],
            [1.0, 1.0, 0.7],
            rot=LYING_X,
            pos=(0, 0, dc / 2),
        ),
        "plastic",
        cap,
    )
    b.add(
        "clip",
        box((0.8 * lc, 0.004, 0.002), (lb + 0.45 * lc - 0.012, 0, dc + 0.001)),
        "metal",
        "metal",
    )
    b.grasps_along("body", (0.015, 0.0), (lb - 0.025, 0.0), 3)
    b.grasp("cap", lb + 0.4 * lc, 0.0, HALF_PI)


@generator("marker")
def marker(b: Builder) -> None:
    lb, rb = b.u(0.085, 0.1), b.u(0.0095, 0.011)
    rc, lc = 1.1 * rb, b.u(0.04, 0.05)
    b.add(
        "body",
        lying_hull([0.0, 0.003, lb], [rb - 0.0015, rb, rb], 0.9 * rb, n=14),
        "plastic",
        "white_plastic",
    )
    b.add(
        "cap",
        lying_hull([lb - 0.012, lb + lc - 0.006, lb + lc], [rc, rc, 0.7 * rc], 0.9 * rc, n=14),
        "plastic",
        "plastic",
    )
    b.grasps_along("body", (0.015, 0.0), (lb - 0.02, 0.0), 3)
    b.grasp("cap", lb + 0.45 * lc, 0.0, HALF_PI)


@generator("book")
def book(b: Builder) -> None:
    length, w, t = b.u(0.1, 0.14), b.u(0.058, 0.068), b.u(0.022, 0.04)
    cover = b.rgba("cover")
    b.add(
        "cover",
        [
            box((length, w, 0.002), (0, 0, 0.001)),
            box((length, w, 0.002), (0, 0, t - 0.001)),
            box((length, 0.003, t), (0, -w / 2 + 0.0015, t / 2)),
        ],
        "paper",
        cover,
    )
    b.add(
        "pages", box((length - 0.004, w - 0.005, t - 0.004), (0, 0.0005, t / 2)), "paper", "pages"
    )
    across_x(b, "cover", length)


@generator("box")
def box_(b: Builder) -> None:
    length, w, h = b.u(0.06, 0.15), b.u(0.045, 0.066), b.u(0.03, 0.1)
    b.add("body", box((length, w, h - 0.004), (0, 0, (h - 0.004) / 2)), "cardboard", "cardboard")
    b.add(
        "lid", box((length + 0.003, w + 0.003, 0.012), (0, 0, h - 0.006)), "cardboard", "cardboard"
    )
    across_x(b, "body", length)
    across_x(b, "lid", length, 2)
    b.grasp("body", 0.0, 0.0, 0.0)


@generator("stapler")
def stapler(b: Builder) -> None:
    length, w = b.u(0.12, 0.155), b.u(0.032, 0.042)
    colour = b.rgba("plastic")
    b.add("base", bar_x(-length / 2, length / 2, w, 0.01, chamfer=0.3), "metal", "dark")
    hb, hf = b.u(0.045, 0.058), b.u(0.03, 0.04)
    b.add(
        "arm",
        tapered_bar(
            -length / 2 + 0.004, length / 2 - 0.002, 0.9 * w, 0.9 * w, hb - 0.01, hf - 0.01, z0=0.01
        ),
        "plastic",
        colour,
    )
    b.add(
        "base",
        cylinder(
            0.009, -0.45 * w, 0.45 * w, 10, rot=rot_x(HALF_PI), pos=(-length / 2 + 0.01, 0, 0.02)
        ),
        "metal",
        "metal",
    )
    b.grasps_along("arm", (-0.28 * length, 0.0), (0.38 * length, 0.0), 4)


@generator("tape")
def tape(b: Builder) -> None:
    ri, tt, h = b.u(0.018, 0.034), b.u(0.006, 0.016), b.u(0.019, 0.05)
    tc = 0.003
    b.add("core", wall((ri, ri + tc), (ri, ri + tc), 0.0, h, 10), "cardboard", "cardboard")
    b.add(
        "roll",
        wall((ri + tc, ri + tc + tt), (ri + tc, ri + tc + tt), 0.0, h * 0.98, 10),
        "plastic",
        "plastic",
    )
    b.grasps_around("roll", ri + (tc + tt) / 2, 5)
    b.grasp("roll", 0.0, 0.0, 0.0, z=h - 0.01)
    b.grasp("roll", 0.0, 0.0, HALF_PI, z=h - 0.01)
