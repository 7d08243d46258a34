"""Cutlery, kitchen utensils and hand tools: all lie flat along x.

Handles are at least 1.8 cm tall so a top-down gripper can close on them (plausibility over
realism: a real spoon handle is 3 mm thick).
"""

from __future__ import annotations

import numpy as np

from s2g_bench.sim.objects.builder import Builder
from s2g_bench.sim.objects.categories import (
    HALF_PI,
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
    ellipsoid,
    hull,
    loft_along,
    prism,
    rot_y,
    wall,
)


def _handle(b: Builder, x0: float, length: float, palette: str, material: str) -> None:
    """A raised, slightly widening handle bar from x0 to x0 + length, with grasps along it."""
    w0, w1, h = b.u(0.011, 0.014), b.u(0.014, 0.019), b.u(0.019, 0.023)
    b.add("handle", tapered_bar(x0, x0 + length, w0, w1, h, h), material, palette)
    b.grasps_along("handle", (x0 + 0.012, 0.0), (x0 + length - 0.01, 0.0), 4)


def _neck(b: Builder, x0: float, x1: float, z0: float = 0.0) -> None:
    """A thin strip rising from a flat head (bowl, tines, blade) to the handle's height."""
    b.add("handle", tapered_bar(x0, x1, 0.006, 0.011, 0.004, 0.019, z0=z0), "metal", "metal")


@generator("spoon")
def spoon(b: Builder) -> None:
    a, w, hb = b.u(0.02, 0.026), b.u(0.014, 0.018), b.u(0.007, 0.01)
    metal = b.rgba("metal")
    b.add("bowl", ellipsoid((a, w, hb), (0, 0, 0), 14, 4, cut_bottom=0.0), "metal", metal)
    _neck(b, 0.8 * a, a + 0.028)
    _handle(b, a + 0.024, b.u(0.08, 0.1), "metal", "metal")


@generator("fork")
def fork(b: Builder) -> None:
    lt, wh, k = b.u(0.03, 0.04), b.u(0.02, 0.026), 3 + int(b.rng.integers(2))
    metal = b.rgba("metal")
    for y in np.linspace(-wh / 2 + 0.0014, wh / 2 - 0.0014, k):
        b.add("tines", box((lt, 0.0028, 0.004), (lt / 2, y, 0.002)), "metal", metal)
    b.add("tines", tapered_bar(lt - 0.002, lt + 0.016, wh, 0.009, 0.005, 0.005), "metal", metal)
    _neck(b, lt + 0.012, lt + 0.035)
    _handle(b, lt + 0.03, b.u(0.08, 0.1), "metal", "metal")


@generator("knife")
def knife(b: Builder) -> None:
    lb, hw, th = b.u(0.085, 0.11), b.u(0.009, 0.013), 0.0025
    outline = np.array(
        [
            [0, -hw],
            [0.6 * lb, -hw],
            [0.88 * lb, -0.45 * hw],
            [lb, 0.6 * hw],
            [0.95 * lb, hw],
            [0, hw],
        ]
    )
    pts = np.concatenate([np.column_stack([outline, np.full(6, z)]) for z in (0.0, th)])
    b.add("blade", hull(pts), "metal", "metal")
    lh, w, h = b.u(0.07, 0.085), b.u(0.015, 0.02), b.u(0.019, 0.024)
    b.add("handle", bar_x(-lh, 0.004, w, h), "wood", b.rgba("wood"))
    b.grasps_along("handle", (-lh + 0.012, 0.0), (-0.012, 0.0), 4)


@generator("spatula")
def spatula(b: Builder) -> None:
    lb, wb = b.u(0.06, 0.075), b.u(0.055, 0.07)
    outline = np.array([[0, -wb / 2], [lb, -0.013], [lb, 0.013], [0, wb / 2]])
    colour = b.rgba("plastic")
    b.add("blade", prism(outline, 0.0, 0.003), "plastic", colour)
    _neck(b, lb - 0.005, lb + 0.028)
    lh = min(b.u(0.08, 0.1), 0.195 - lb - 0.025)
    _handle(b, lb + 0.024, lh, "plastic", "plastic")


@generator("ladle")
def ladle(b: Builder) -> None:
    r1, hb, t = b.u(0.03, 0.038), b.u(0.032, 0.042), 0.003
    r0 = r1 * b.u(0.55, 0.7)
    metal = b.rgba("metal")
    b.add("bowl", cylinder(r0, 0.0, 0.004, 12), "metal", metal)
    b.add("bowl", wall((r0 - t, r0), (r1 - t, r1), 0.002, hb, 12), "metal", metal)
    run, w, th = min(b.u(0.1, 0.12), 0.195 - 2 * r1), b.u(0.012, 0.016), b.u(0.007, 0.009)
    # A sloping bar from just above the rim down to the table, so the ladle rests on three
    # points (bowl base and the handle's end) instead of tipping.
    x_top, z_top = -r1 + 0.003, hb + 0.002
    ang = np.arctan2(z_top - th, run)
    length = (z_top - th * np.cos(ang)) / np.sin(ang)
    mid = [x_top - length / 2 * np.cos(ang) + th / 2 * np.sin(ang), 0.0, z_top / 2]
    b.add("handle", box((length, w, th), mid, rot_y(-ang)), "metal", metal)
    b.grasps_along("handle", (x_top - 0.012, 0.0), (x_top - 0.045, 0.0), 4)


@generator("hammer")
def hammer(b: Builder) -> None:
    lh, hw, hh = b.u(0.13, 0.152), b.u(0.02, 0.025), b.u(0.022, 0.027)
    b.add("handle", bar_x(0.0, lh + 0.004, hw, hh, chamfer=0.35), "wood", b.rgba("wood"))
    b.grasps_along("handle", (0.015, 0.0), (lh - 0.03, 0.0), 4)
    hx, ly, hz = b.u(0.022, 0.028), b.u(0.075, 0.09), b.u(0.025, 0.03)
    xh = lh + hx / 2
    metal = b.rgba("dark_metal")
    b.add("head", box((hx, 0.032, hz), (xh, 0.0, hz / 2)), "metal", metal)
    face = loft_along(
        circle_polygon(12),
        [0.015, ly / 2],
        [hz / 2, hz / 2],
        rot=np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]),
        pos=(xh, 0.0, hz / 2),
    )
    corners = np.array(
        [
            [xh - hx / 2, -0.015, 0],
            [xh + hx / 2, -0.015, 0],
            [xh + hx * 0.3, -ly / 2, 0],
            [xh - hx * 0.3, -ly / 2, 0],
            [xh - hx / 2, -0.015, hz],
            [xh + hx / 2, -0.015, hz],
            [xh + hx * 0.3, -ly / 2, 0.009],
            [xh - hx * 0.3, -ly / 2, 0.009],
        ]
    )
    claw = hull(corners)
    b.add("head", [face, claw], "metal", metal)
    for y in (0.028, -0.025):
        b.grasp("head", xh, y, 0.0)


@generator("screwdriver")
def screwdriver(b: Builder) -> None:
    lh, d = b.u(0.08, 0.1), b.u(0.024, 0.03)
    rad = d / np.sqrt(3.0)
    b.add(
        "handle",
        loft_along(
            circle_polygon(6, rad, rad), [0.0, lh], [1.0, 1.0], rot=LYING_X, pos=(0.0, 0.0, d / 2)
        ),
        "plastic",
        "grip",
    )
    b.grasps_along("handle", (0.015, 0.0), (lh - 0.015, 0.0), 3)
    rs, ls = b.u(0.0025, 0.0035), min(b.u(0.06, 0.09), 0.185 - lh)
    metal = b.rgba("metal")
    for ts, ss in (([lh - 0.005, lh + 0.012], [0.006, rs]), ([lh + 0.01, lh + ls], [rs, rs])):
        piece = loft_along(circle_polygon(10), ts, ss, rot=LYING_X, pos=(0.0, 0.0, d / 2))
        b.add("shaft", piece, "metal", metal)
    b.add("shaft", box((0.008, 2.2 * rs, 0.0012), (lh + ls + 0.003, 0.0, d / 2)), "metal", metal)


@generator("wrench")
def wrench(b: Builder) -> None:
    length, w, h = b.u(0.1, 0.14), b.u(0.013, 0.018), b.u(0.018, 0.021)
    metal = b.rgba("metal")
    b.add("handle", bar_x(0.0, length, w, h, chamfer=0.3), "metal", metal)
    b.grasps_along("handle", (0.018, 0.0), (length - 0.018, 0.0), 4)
    g, hh = b.u(0.01, 0.016), 0.9 * h
    pw = 0.008
    b.add("head", box((0.009, g + 2 * pw, hh), (length + 0.0045, 0.0, hh / 2)), "metal", metal)
    for s in (-1.0, 1.0):
        b.add(
            "head",
            box((0.018, pw, hh), (length + 0.018, s * (g / 2 + pw / 2), hh / 2)),
            "metal",
            metal,
        )
    ri = b.u(0.007, 0.009)
    ro = ri + 0.007
    b.add("ring", wall((ri, ro), (ri, ro), 0.0, hh, 8, center=(-ro + 0.004, 0.0)), "metal", metal)


@generator("flashlight")
def flashlight(b: Builder) -> None:
    lb, rb, lh = b.u(0.1, 0.13), b.u(0.013, 0.016), b.u(0.03, 0.04)
    rh, zc = rb * b.u(1.3, 1.55), rb * 0.9
    body = b.rgba("dark")
    b.add("body", lying_hull([0.0, 0.004, lb], [rb - 0.002, rb, rb], zc, n=12), "metal", body)
    b.add(
        "head",
        lying_hull([lb - 0.002, lb + 0.4 * lh, lb + lh], [rb, rh, rh], zc, n=14),
        "metal",
        body,
    )
    b.add("switch", box((0.012, 0.008, 0.006), (0.6 * lb, 0.0, zc + rb + 0.001)), "rubber", "grip")
    b.grasps_along("body", (0.015, 0.0), (lb - 0.02, 0.0), 4)
    b.grasp("head", lb + 0.7 * lh, 0.0, HALF_PI)


@generator("paintbrush")
def paintbrush(b: Builder) -> None:
    lh, w, h = b.u(0.09, 0.11), b.u(0.018, 0.024), b.u(0.018, 0.022)
    b.add("handle", bar_x(0.0, lh, w, h, chamfer=0.4), "wood", b.rgba("wood"))
    b.grasps_along("handle", (0.015, 0.0), (lh - 0.012, 0.0), 3)
    wf, lbr = b.u(0.035, 0.05), b.u(0.035, 0.045)
    b.add("ferrule", tapered_bar(lh - 0.004, lh + 0.02, w, wf, 0.014, 0.013), "metal", "metal")
    b.add(
        "bristles",
        tapered_bar(lh + 0.02, lh + 0.02 + lbr, 0.95 * wf, wf, 0.012, 0.005),
        "bristle",
        "bristle",
    )


@generator("scissors")
def scissors(b: Builder) -> None:
    lb, ri, hz = b.u(0.07, 0.095), b.u(0.009, 0.011), b.u(0.02, 0.024)
    ro = ri + b.u(0.0085, 0.011)
    metal = b.rgba("metal")
    for k, s in enumerate((-1.0, 1.0)):
        a = s * 0.04
        tip = np.array([lb * np.cos(a), lb * np.sin(a)])
        side = np.array([-np.sin(a), np.cos(a)]) * s
        outline = np.array([[0, 0], [0, 0.009 * s], tip + 0.002 * side, tip])
        pts = np.concatenate(
            [np.column_stack([outline, np.full(4, z)]) for z in (0.0025 * k, 0.0025 * (k + 1))]
        )
        b.add("blade", hull(pts), "metal", metal)
    grip = b.rgba("plastic")
    for s in (-1.0, 1.0):
        c = (-ro - 0.012, s * (ro + 0.002))
        b.add("handle", wall((ri, ro), (ri, ro), 0.0, hz, 8, center=c), "plastic", grip)
        b.add("handle", box((0.02, 0.008, 0.006), (-0.012, s * 0.006, 0.003)), "plastic", grip)
        b.grasps_around("handle", (ri + ro) / 2, 4, center=c)
        b.grasp("handle", c[0], c[1], 0.0, z=hz - 0.006)
    b.add("blade", cylinder(0.004, 0.0, 0.0065, 10), "metal", metal)
