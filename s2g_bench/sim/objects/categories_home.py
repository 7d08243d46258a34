"""Electronics, stationery, toiletries, decor and toys."""

from __future__ import annotations

import numpy as np

from s2g_bench.sim.objects.builder import Builder
from s2g_bench.sim.objects.categories import (
    HALF_PI,
    around,
    bar_x,
    generator,
    lying_hull,
    tapered_bar,
)
from s2g_bench.sim.objects.primitives import (
    LYING_X,
    box,
    capsule,
    capsule_chain,
    circle_polygon,
    cylinder,
    ellipsoid,
    frustum,
    hull,
    loft_along,
    rot_x,
    rot_y,
    rot_z,
    rounded_rect_polygon,
    wall,
)


def _across(b: Builder, part: str, length: float, n: int = 3, **kw) -> None:
    """Proposals closing along y, spread over the middle of an object lying along x."""
    b.grasps_along(part, (-0.3 * length, 0.0), (0.3 * length, 0.0), n, **kw)


@generator("remote_control")
def remote_control(b: Builder) -> None:
    length, w, h = b.u(0.14, 0.19), b.u(0.04, 0.052), b.u(0.018, 0.024)
    b.add("body", bar_x(-length / 2, length / 2, w, h, chamfer=0.3), "plastic", "dark")
    keys = b.rgba("plastic")
    for i in range(4):
        for j in (-1, 0, 1):
            c = (-0.25 * length + i * 0.016, j * 0.011, h + 0.001)
            b.add("buttons", box((0.009, 0.007, 0.004), c), "rubber", keys)
    b.add("buttons", cylinder(0.0055, h - 0.001, h + 0.003, 10, pos=(0.33 * length, 0, 0)),
          "rubber", keys)  # fmt: skip
    _across(b, "body", length, 4)


@generator("cellular_telephone")
def cellular_telephone(b: Builder) -> None:
    length, w, h = b.u(0.12, 0.15), b.u(0.058, 0.067), b.u(0.018, 0.021)
    b.add("body", bar_x(-length / 2, length / 2, w, h, chamfer=0.35), "plastic", "dark")
    b.add("screen", box((0.85 * length, 0.82 * w, 0.0012), (0, 0, h + 0.0004)), "glass", "screen")
    _across(b, "body", length)


@generator("computer_mouse")
def computer_mouse(b: Builder) -> None:
    length, w, h = b.u(0.1, 0.12), b.u(0.055, 0.064), b.u(0.034, 0.042)
    shell = b.rgba("dark")
    b.add("body", ellipsoid((length / 2, w / 2, h), (0, 0, 0), 16, 7, cut_bottom=0.0),
          "plastic", shell)  # fmt: skip
    cap = ellipsoid((length / 2 * 1.01, w / 2 * 1.01, h * 1.025), (0, 0, 0), 16, 7,
                    cut_bottom=0.0).vertices  # fmt: skip
    front = cap[(cap[:, 0] > 0.08 * length) & (cap[:, 2] > 0.55 * h)]
    b.add("buttons", hull(np.concatenate([front, front * [1, 1, 0.97]])), "plastic", shell)
    zw = h * np.sqrt(1 - 0.25**2) * 1.02
    b.add("wheel", cylinder(0.0055, -0.002, 0.002, 10, rot=rot_x(HALF_PI),
                            pos=(0.25 * length, 0, zw - 0.002)), "rubber", "grip")  # fmt: skip
    for x in (-0.15 * length, 0.0, 0.12 * length):
        b.grasp("body", x, 0.0, HALF_PI, z=0.45 * h)


@generator("headphones")
def headphones(b: Builder) -> None:
    rb, rr = b.u(0.055, 0.065), b.u(0.009, 0.011)
    rc, hc = b.u(0.026, 0.032), b.u(0.022, 0.03)
    t = np.linspace(0.0, np.pi, 8)
    arc = np.stack([rb * np.cos(t), rb * np.sin(t), np.full(8, rr)], axis=1)
    b.add("headband", capsule_chain(arc, rr, segments=8), "plastic", "dark")
    cups = b.rgba("dark")
    for s in (-1.0, 1.0):
        b.add("ear_cup", cylinder(rc, 0.0, hc, 16, pos=(s * rb, 0.0, 0.0)), "plastic", cups)
        b.add("ear_cup", cylinder(rc * 0.8, hc - 0.001, hc + 0.006, 14, pos=(s * rb, 0, 0)),
              "foam", cups * [0.7, 0.7, 0.7, 1.0])  # fmt: skip
        b.grasp("ear_cup", s * rb, 0.0, 0.0)
    for a in (np.pi / 3, HALF_PI, 2 * np.pi / 3):
        b.grasp("headband", rb * np.cos(a), rb * np.sin(a), a)


@generator("camera")
def camera(b: Builder) -> None:
    w, d, h = b.u(0.1, 0.122), b.u(0.035, 0.046), b.u(0.06, 0.072)
    body = b.rgba("dark")
    b.add("body", bar_x(-w / 2, w / 2, d, h, chamfer=0.15), "plastic", body)
    b.add("body", box((0.03, 0.7 * d, 0.012), (0.0, 0.0, h + 0.005)), "plastic", body)
    rl, ll = b.u(0.019, 0.024), b.u(0.025, 0.04)
    xl = 0.12 * w
    b.add("lens", [cylinder(rl, 0.0, ll, 16, rot=rot_x(HALF_PI), pos=(xl, -d / 2 + 0.002, 0.45 * h)),
                   cylinder(rl * 0.8, ll - 0.001, ll + 0.002, 14, rot=rot_x(HALF_PI),
                            pos=(xl, -d / 2 + 0.002, 0.45 * h))], "glass", body * [0.6, 0.6, 0.6, 1])  # fmt: skip
    b.add("button", cylinder(0.005, h - 0.001, h + 0.005, 10, pos=(0.3 * w, 0, 0)), "metal",
          "metal")  # fmt: skip
    for x in (-0.38 * w, -0.3 * w, 0.4 * w):
        b.grasp("body", x, 0.0, HALF_PI)
    b.grasp("lens", xl, -d / 2 - ll / 2, 0.0)


@generator("pen")
def pen(b: Builder) -> None:
    lb, d = b.u(0.09, 0.11), b.u(0.018, 0.02)
    hexagon = circle_polygon(6, d / np.sqrt(3), d / np.sqrt(3))
    b.add("body", loft_along(hexagon, [0.0, lb], [1.0, 1.0], rot=LYING_X, pos=(0, 0, d / 2)),
          "plastic", "plastic")  # fmt: skip
    dc, lc = 1.1 * d, b.u(0.035, 0.045)
    cap = b.rgba("plastic")
    b.add("cap", loft_along(hexagon * 1.1, [lb - 0.012, lb + lc - 0.006, lb + lc],
                            [1.0, 1.0, 0.7], rot=LYING_X, pos=(0, 0, dc / 2)), "plastic", cap)  # fmt: skip
    b.add("clip", box((0.8 * lc, 0.004, 0.002), (lb + 0.45 * lc - 0.012, 0, dc + 0.001)),
          "metal", "metal")  # fmt: skip
    b.grasps_along("body", (0.015, 0.0), (lb - 0.025, 0.0), 3)
    b.grasp("cap", lb + 0.4 * lc, 0.0, HALF_PI)


@generator("marker")
def marker(b: Builder) -> None:
    lb, rb = b.u(0.085, 0.1), b.u(0.0095, 0.011)
    rc, lc = 1.1 * rb, b.u(0.04, 0.05)
    b.add("body", lying_hull([0.0, 0.003, lb], [rb - 0.0015, rb, rb], 0.9 * rb, n=14),
          "plastic", "white_plastic")  # fmt: skip
    b.add("cap", lying_hull([lb - 0.012, lb + lc - 0.006, lb + lc], [rc, rc, 0.7 * rc], 0.9 * rc,
                            n=14), "plastic", "plastic")  # fmt: skip
    b.grasps_along("body", (0.015, 0.0), (lb - 0.02, 0.0), 3)
    b.grasp("cap", lb + 0.45 * lc, 0.0, HALF_PI)


@generator("book")
def book(b: Builder) -> None:
    length, w, t = b.u(0.1, 0.14), b.u(0.058, 0.068), b.u(0.022, 0.04)
    cover = b.rgba("cover")
    b.add("cover", [box((length, w, 0.002), (0, 0, 0.001)), box((length, w, 0.002), (0, 0, t - 0.001)),
                    box((length, 0.003, t), (0, -w / 2 + 0.0015, t / 2))], "paper", cover)  # fmt: skip
    b.add(
        "pages", box((length - 0.004, w - 0.005, t - 0.004), (0, 0.0005, t / 2)), "paper", "pages"
    )
    _across(b, "cover", length)


@generator("box")
def box_(b: Builder) -> None:
    length, w, h = b.u(0.06, 0.15), b.u(0.045, 0.066), b.u(0.03, 0.1)
    b.add("body", box((length, w, h - 0.004), (0, 0, (h - 0.004) / 2)), "cardboard", "cardboard")
    b.add("lid", box((length + 0.003, w + 0.003, 0.012), (0, 0, h - 0.006)), "cardboard",
          "cardboard")  # fmt: skip
    _across(b, "body", length)
    _across(b, "lid", length, 2)
    b.grasp("body", 0.0, 0.0, 0.0)


@generator("stapler")
def stapler(b: Builder) -> None:
    length, w = b.u(0.12, 0.155), b.u(0.032, 0.042)
    colour = b.rgba("plastic")
    b.add("base", bar_x(-length / 2, length / 2, w, 0.01, chamfer=0.3), "metal", "dark")
    hb, hf = b.u(0.045, 0.058), b.u(0.03, 0.04)
    b.add("arm", tapered_bar(-length / 2 + 0.004, length / 2 - 0.002, 0.9 * w, 0.9 * w, hb - 0.01,
                             hf - 0.01, z0=0.01), "plastic", colour)  # fmt: skip
    b.add("base", cylinder(0.009, -0.45 * w, 0.45 * w, 10, rot=rot_x(HALF_PI),
                           pos=(-length / 2 + 0.01, 0, 0.02)), "metal", "metal")  # fmt: skip
    b.grasps_along("arm", (-0.28 * length, 0.0), (0.38 * length, 0.0), 4)


@generator("sponge")
def sponge(b: Builder) -> None:
    length, w, h = b.u(0.08, 0.11), b.u(0.05, 0.066), b.u(0.025, 0.035)
    b.add("body", box((length, w, 0.75 * h), (0, 0, 0.375 * h)), "foam", "sponge")
    b.add("scrubber", box((length, w, 0.25 * h), (0, 0, 0.875 * h)), "foam", "scrub")
    _across(b, "body", length)


@generator("toothbrush")
def toothbrush(b: Builder) -> None:
    lh, h = b.u(0.11, 0.13), b.u(0.018, 0.021)
    colour = b.rgba("plastic")
    b.add("handle", tapered_bar(0.0, lh, 0.016, 0.012, h, h), "plastic", colour)
    b.add("handle", tapered_bar(lh - 0.002, lh + 0.03, 0.012, 0.009, h, 0.007), "plastic", colour)
    b.add("head", box((0.026, 0.012, 0.006), (lh + 0.042, 0, 0.003)), "plastic", colour)
    b.add("bristles", box((0.022, 0.011, b.u(0.009, 0.012)), (lh + 0.042, 0, 0.0105)),
          "bristle", "bristle")  # fmt: skip
    b.grasps_along("handle", (0.015, 0.0), (lh - 0.015, 0.0), 4)


@generator("candle")
def candle(b: Builder) -> None:
    r, h = b.u(0.022, 0.034), b.u(0.05, 0.11)
    b.add("body", cylinder(r, 0.0, h, 18), "wax", "wax")
    b.add("wick", cylinder(0.0012, h - 0.002, h + 0.01, 6), "wax", "dark")
    around(b, "body", 3)


@generator("tape")
def tape(b: Builder) -> None:
    ri, tt, h = b.u(0.018, 0.034), b.u(0.006, 0.016), b.u(0.019, 0.05)
    tc = 0.003
    b.add("core", wall((ri, ri + tc), (ri, ri + tc), 0.0, h, 10), "cardboard", "cardboard")
    b.add("roll", wall((ri + tc, ri + tc + tt), (ri + tc, ri + tc + tt), 0.0, h * 0.98, 10),
          "plastic", "plastic")  # fmt: skip
    b.grasps_around("roll", ri + (tc + tt) / 2, 5)
    b.grasp("roll", 0.0, 0.0, 0.0, z=h - 0.01)
    b.grasp("roll", 0.0, 0.0, HALF_PI, z=h - 0.01)


@generator("soap")
def soap(b: Builder) -> None:
    length, w, h = b.u(0.07, 0.092), b.u(0.045, 0.06), b.u(0.02, 0.03)
    poly = rounded_rect_polygon(w, h, 0.4 * h) + [0.0, h / 2]
    e = 0.006
    b.add("body", loft_along(poly, [-length / 2 - e, -length / 2, length / 2, length / 2 + e],
                             [0.75, 1.0, 1.0, 0.75], rot=LYING_X), "soap", "soap")  # fmt: skip
    _across(b, "body", length)


@generator("teddy_bear")
def teddy_bear(b: Builder) -> None:
    s = b.u(0.85, 1.12)
    fur = b.rgba("plush", 0.03)
    bz = 0.045 * s
    b.add("body", ellipsoid((0.038 * s, 0.034 * s, bz), (0, 0, 0.8 * bz), 14, 8, cut_bottom=-0.8),
          "plush", fur)  # fmt: skip
    rh = 0.03 * s
    hz = 1.8 * bz + 0.7 * rh
    b.add("head", ellipsoid((rh, 0.95 * rh, rh), (0, 0, hz), 14, 8), "plush", fur)
    light = np.clip(fur + [0.15, 0.15, 0.15, 0.0], 0, 1)
    b.add("snout", ellipsoid((0.012 * s, 0.01 * s, 0.009 * s), (0, -0.9 * rh, hz - 0.25 * rh),
                             10, 5), "plush", light)  # fmt: skip
    for sx in (-1.0, 1.0):
        b.add("ear", ellipsoid((0.011 * s, 0.006 * s, 0.011 * s),
                               (sx * 0.7 * rh, 0, hz + 0.75 * rh), 10, 5), "plush", fur)  # fmt: skip
        b.add("arm", capsule((sx * 0.03 * s, -0.004 * s, 0.065 * s),
                             (sx * 0.046 * s, -0.02 * s, 0.03 * s), 0.011 * s, 8), "plush", fur)  # fmt: skip
        b.add("leg", capsule((sx * 0.018 * s, 0.0, 0.012 * s), (sx * 0.022 * s, -0.045 * s, 0.012 * s),
                             0.012 * s, 8), "plush", fur)  # fmt: skip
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
    rad = dh / np.sqrt(3.0) * 2 / 2  # hexagon circumradius for across-flats dh
    hexagon = circle_polygon(6, rad, rad)
    weights = b.rgba("dark_metal")
    for s in (-1.0, 1.0):
        x0, x1 = sorted((s * lb / 2, s * (lb / 2 + tw)))
        b.add("weight", loft_along(hexagon, [x0, x1], [1.0, 1.0], rot=LYING_X, pos=(0, 0, dh / 2)),
              "metal", weights)  # fmt: skip
    rh = b.u(0.013, 0.016)
    b.add("handle", loft_along(circle_polygon(12), [-lb / 2 - 0.004, lb / 2 + 0.004], [rh, rh],
                               rot=LYING_X, pos=(0, 0, dh / 2)), "metal", "metal")  # fmt: skip
    b.grasps_along("handle", (-0.25 * lb, 0.0), (0.25 * lb, 0.0), 3)
