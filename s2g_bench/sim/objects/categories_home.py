"""Toiletries, decor, toys and sports: soap, sponges, candles, plants, a teddy bear."""

from __future__ import annotations

import numpy as np

from s2g_bench.sim.objects.builder import Builder
from s2g_bench.sim.objects.categories import (
    across_x,
    around,
    generator,
    tapered_bar,
)
from s2g_bench.sim.objects.primitives import (
    LYING_X,
    box,
    capsule,
    circle_polygon,
    cylinder,
    ellipsoid,
    frustum,
    loft_along,
    rot_y,
    rot_z,
    rounded_rect_polygon,
)


@generator("sponge")
def sponge(b: Builder) -> None:
    length, w, h = b.u(0.08, 0.11), b.u(0.05, 0.066), b.u(0.025, 0.035)
    b.add("body", box((length, w, 0.75 * h), (0, 0, 0.375 * h)), "foam", "sponge")
    b.add("scrubber", box((length, w, 0.25 * h), (0, 0, 0.875 * h)), "foam", "scrub")
    across_x(b, "body", length)


@generator("toothbrush")
def toothbrush(b: Builder) -> None:
    lh, h = b.u(0.11, 0.13), b.u(0.018, 0.021)
    colour = b.rgba("plastic")
    b.add("handle", tapered_bar(0.0, lh, 0.016, 0.012, h, h), "plastic", colour)
    b.add("handle", tapered_bar(lh - 0.002, lh + 0.03, 0.012, 0.009, h, 0.007), "plastic", colour)
    b.add("head", box((0.026, 0.012, 0.006), (lh + 0.042, 0, 0.003)), "plastic", colour)
    b.add(
        "bristles",
        box((0.022, 0.011, b.u(0.009, 0.012)), (lh + 0.042, 0, 0.0105)),
        "bristle",
        "bristle",
    )
    b.grasps_along("handle", (0.015, 0.0), (lh - 0.015, 0.0), 4)


@generator("candle")
def candle(b: Builder) -> None:
    r, h = b.u(0.022, 0.034), b.u(0.05, 0.11)
    b.add("body", cylinder(r, 0.0, h, 18), "wax", "wax")
    b.add("wick", cylinder(0.0012, h - 0.002, h + 0.01, 6), "wax", "dark")
    around(b, "body", 3)


@generator("soap")
def soap(b: Builder) -> None:
    length, w, h = b.u(0.07, 0.092), b.u(0.045, 0.06), b.u(0.02, 0.03)
    poly = rounded_rect_polygon(w, h, 0.4 * h) + [0.0, h / 2]
    e = 0.006
    b.add(
        "body",
        loft_along(
            poly,
            [-length / 2 - e, -length / 2, length / 2, length / 2 + e],
            [0.75, 1.0, 1.0, 0.75],
            rot=LYING_X,
        ),
        "soap",
        "soap",
    )
    across_x(b, "body", length)


@generator("teddy_bear")
def teddy_bear(b: Builder) -> None:
    s = b.u(0.85, 1.12)
    fur = b.rgba("plush", 0.03)
    bz = 0.045 * s
    b.add(
        "body",
        ellipsoid((0.038 * s, 0.034 * s, bz), (0, 0, 0.8 * bz), 14, 8, cut_bottom=-0.8),
        "plush",
        fur,
    )
    rh = 0.03 * s
    hz = 1.8 * bz + 0.7 * rh
    b.add("head", ellipsoid((rh, 0.95 * rh, rh), (0, 0, hz), 14, 8), "plush", fur)
    light = np.clip(fur + [0.15, 0.15, 0.15, 0.0], 0, 1)
    b.add(
        "snout",
        ellipsoid((0.012 * s, 0.01 * s, 0.009 * s), (0, -0.9 * rh, hz - 0.25 * rh), 10, 5),
        "plush",
        light,
    )
    for sx in (-1.0, 1.0):
        b.add(
            "ear",
            ellipsoid((0.011 * s, 0.006 * s, 0.011 * s), (sx * 0.7 * rh, 0, hz + 0.75 * rh), 10, 5),
            "plush",
            fur,
        )
        b.add(
            "arm",
            capsule(
                (sx * 0.03 * s, -0.004 * s, 0.065 * s),
                (sx * 0.046 * s, -0.02 * s, 0.03 * s),
                0.011 * s,
                8,
            ),
            "plush",
            fur,
        )
        b.add(
            "leg",
            capsule(
                (sx * 0.018 * s, 0.0, 0.012 * s),
                (sx * 0.022 * s, -0.045 * s, 0.012 * s),
                0.012 * s,
                8,
            ),
            "plush",
            fur,
        )
    around(b, "head", 2, z=hz)
    b.grasp("head", 0.0, 0.0, np.pi / 4, z=hz)


@generator("potted_plant")
def potted_plant(b: Builder) -> None:
    rb, rt, hp = b.u(0.022, 0.028), b.u(0.029, 0.034), b.u(0.055, 0.08)
    b.add("pot", frustum(rb, rt, 0.0, hp, 16), "ceramic", "terracotta")
    b.add("soil", cylinder(rt - 0.003, hp - 0.002, hp + 0.003, 14), "soil", "soil")
    green = b.rgba("leaf")
    n = 6 + int(b.rng.integers(4))
    for k in range(n):
        a, tilt = 2 * np.pi * k / n + b.u(-0.2, 0.2), b.u(0.2, 0.5)
        lz, rho = b.u(0.01, 0.015), b.u(0.003, 0.009)
        rot = rot_z(a) @ rot_y(tilt)
        c = rot_z(a) @ np.array([rho + np.sin(tilt) * lz, 0.0, 0.0]) + [
            0,
            0,
            hp + 0.002 + lz * np.cos(tilt),
        ]
        b.add("leaves", ellipsoid((0.007, 0.004, lz), c, 8, 5, rot=rot), "leaf", green)
    around(b, "pot", 3)


@generator("vase")
def vase(b: Builder) -> None:
    rb, bz = b.u(0.035, 0.045), b.u(0.04, 0.055)
    rn, hn = b.u(0.014, 0.02), b.u(0.04, 0.065)
    colour = b.rgba("ceramic")
    zc = 0.85 * bz
    b.add("body", ellipsoid((rb, rb, bz), (0, 0, zc), 16, 9, cut_bottom=-0.85), "ceramic", colour)
    b.add("body", frustum(0.7 * rb, rn, zc + 0.7 * bz, zc + bz + 0.01, 16), "ceramic", colour)
    zt = zc + bz + hn
    b.add("neck", cylinder(rn, zc, zt - 0.004, 14), "ceramic", colour)
    b.add("lip", frustum(rn, 1.35 * rn, zt - 0.012, zt, 14), "ceramic", colour)
    around(b, "neck", 2, z=zt - 0.024)
    around(b, "lip", 2, phase=np.pi / 4)


@generator("dumbbell")
def dumbbell(b: Builder) -> None:
    dh, tw, lb = b.u(0.05, 0.06), b.u(0.022, 0.03), b.u(0.08, 0.1)
    rad = dh / np.sqrt(3.0)  # circumradius of a hexagon dh across the flats
    hexagon = circle_polygon(6, rad, rad)
    weights = b.rgba("dark_metal")
    for s in (-1.0, 1.0):
        x0, x1 = sorted((s * lb / 2, s * (lb / 2 + tw)))
        b.add(
            "weight",
            loft_along(hexagon, [x0, x1], [1.0, 1.0], rot=LYING_X, pos=(0, 0, dh / 2)),
            "metal",
            weights,
        )
    rh = b.u(0.013, 0.016)
    b.add(
        "handle",
        loft_along(
            circle_polygon(12),
            [-lb / 2 - 0.004, lb / 2 + 0.004],
            [rh, rh],
            rot=LYING_X,
            pos=(0, 0, dh / 2),
        ),
        "metal",
        "metal",
    )
    b.grasps_along("handle", (-0.25 * lb, 0.0), (0.25 * lb, 0.0), 3)
