"""Fruit and vegetables: ellipsoids and flat-bottomed lying hulls, so nothing rolls away."""

from __future__ import annotations

import numpy as np

from s2g_bench.sim.objects.builder import Builder
from s2g_bench.sim.objects.categories import (
    HALF_PI,
    around,
    generator,
    lying_hull,
    lying_path,
)
from s2g_bench.sim.objects.primitives import (
    box,
    cylinder,
    ellipsoid,
    frame_z,
    frustum,
    rot_z,
)

_CUT = -0.86  # round fruit sit on a small flat disc: cut at 0.86 z-radii below the centre


def _round_fruit(b: Builder, palette: str, r: float, rz: float) -> float:
    """Adds a flat-bottomed ellipsoid body and equator grasps; returns the body's top z."""
    zc = -_CUT * rz
    b.add("body", ellipsoid((r, r, rz), (0, 0, zc), 16, 9, cut_bottom=_CUT), "fruit", palette)
    around(b, "body", 3, z=zc)
    around(b, "body", 2, z=zc + 0.35 * rz, phase=np.pi / 4)
    return zc + rz


def _stem(b: Builder, z: float, length: float, radius: float = 0.0022) -> None:
    d = np.array([b.u(-0.3, 0.3), b.u(-0.3, 0.3), 1.0])
    b.add(
        "stem",
        frustum(radius, 0.8 * radius, 0.0, length, 6, rot=frame_z(d), pos=(0, 0, z)),
        "leaf",
        "stem",
    )


@generator("apple")
def apple(b: Builder) -> None:
    r = b.u(0.03, 0.036)
    top = _round_fruit(b, "apple", r, r * b.u(0.85, 0.95))
    _stem(b, top - 0.006, b.u(0.015, 0.02))


@generator("orange")
def orange(b: Builder) -> None:
    r = b.u(0.03, 0.035)
    top = _round_fruit(b, "orange", r, r * b.u(0.92, 1.0))
    b.add("stem", cylinder(0.005, top - 0.003, top + 0.002, 8), "leaf", "leaf")


@generator("tomato")
def tomato(b: Builder) -> None:
    r = b.u(0.028, 0.035)
    top = _round_fruit(b, "tomato", r, r * b.u(0.72, 0.85))
    green = b.rgba("leaf")
    for k in range(5):
        a = 2 * np.pi * k / 5
        b.add(
            "stem",
            box((0.014, 0.004, 0.002), (0.007 * np.cos(a), 0.007 * np.sin(a), top), rot_z(a)),
            "leaf",
            green,
        )
    b.add("stem", cylinder(0.002, top - 0.002, top + 0.01, 6), "leaf", green)


@generator("lemon")
def lemon(b: Builder) -> None:
    a, s = b.u(0.032, 0.042), b.u(0.024, 0.029)
    zc = 0.85 * s
    t = np.linspace(-0.97, 0.97, 9)
    b.add("body", lying_hull(a * t, s * np.sqrt(1 - t**2), zc, n=14), "fruit", "lemon")
    yellow = b.rgba("lemon")
    for sign in (-1.0, 1.0):
        d = np.array([sign, 0.0, 0.0])
        b.add(
            "tip",
            frustum(
                0.006, 0.0015, 0.0, 0.009, 8, rot=frame_z(d), pos=(sign * (a - 0.004), 0.0, zc)
            ),
            "fruit",
            yellow,
        )
    for x in (-0.3 * a, 0.0, 0.3 * a):
        b.grasp("body", x, 0.0, HALF_PI, z=zc)


@generator("pear")
def pear(b: Builder) -> None:
    rl, h = b.u(0.028, 0.034), b.u(0.085, 0.105)
    ru, hu = rl * b.u(0.58, 0.7), b.u(0.024, 0.03)
    zl, zu = 0.86 * rl * 0.95, h - hu
    colour = b.rgba("pear")
    b.add(
        "body", ellipsoid((rl, rl, 0.95 * rl), (0, 0, zl), 16, 9, cut_bottom=_CUT), "fruit", colour
    )
    b.add("body", ellipsoid((ru, ru, hu), (0, 0, zu), 14, 7), "fruit", colour)
    b.add("body", frustum(0.8 * rl, 0.95 * ru, zl + 0.55 * rl, zu, 14), "fruit", colour)
    _stem(b, h - 0.004, b.u(0.015, 0.022))
    around(b, "body", 2, z=zu)
    around(b, "body", 2, phase=np.pi / 4)


@generator("bell_pepper")
def bell_pepper(b: Builder) -> None:
    d, rl, h = b.u(0.01, 0.014), b.u(0.018, 0.021), b.u(0.06, 0.08)
    colour = b.rgba("pepper")
    hz = h / (0.85 + 0.9)
    for k in range(4):
        a = np.pi / 4 + k * HALF_PI
        c = (d * np.cos(a), d * np.sin(a), 0.85 * hz)
        b.add(
            "body",
            ellipsoid((rl, rl, hz), c, 12, 7, cut_bottom=-0.85, cut_top=0.9),
            "fruit",
            colour,
        )
    green = b.rgba("leaf")
    b.add("stem", cylinder(0.009, h - 0.004, h + 0.003, 10), "leaf", green)
    b.add("stem", cylinder(0.0035, h, h + b.u(0.012, 0.02), 8), "leaf", green)
    around(b, "body", 4, z=0.6 * h)


@generator("carrot")
def carrot(b: Builder) -> None:
    length, s0 = b.u(0.12, 0.145), b.u(0.013, 0.017)
    f = np.linspace(0.0, 1.0, 8)
    radii = np.maximum(s0 * (1.0 - f) ** 0.8, 0.0015)
    zc = 0.75 * s0
    b.add("body", lying_hull(f * length, radii, zc, n=10), "fruit", "carrot")
    green = b.rgba("leaf")
    for a in (-0.45, 0.0, 0.45):
        lx = b.u(0.018, 0.024)
        c = (-0.004 - lx * np.cos(a), -lx * np.sin(a), 0.0025)
        b.add("leaves", ellipsoid((lx, 0.006, 0.0025), c, 10, 5, rot=rot_z(a)), "leaf", green)
    for x in (0.012, 0.03, 0.048):
        b.grasp("body", x, 0.0, HALF_PI)


def _lying_vegetable(b: Builder, length: float, profile: np.ndarray, s: float, palette: str):
    """A lying body along x from -length/2 to length/2 with radius ``s * profile``."""
    zc = 0.8 * s
    xs = np.linspace(-length / 2, length / 2, len(profile))
    b.add("body", lying_hull(xs, s * profile, zc, n=12), "fruit", palette)
    return zc


@generator("cucumber")
def cucumber(b: Builder) -> None:
    length, s = b.u(0.15, 0.185), b.u(0.018, 0.024)
    t = np.linspace(-0.98, 0.98, 11)
    zc = _lying_vegetable(b, length, (1 - np.abs(t) ** 3) ** (1 / 3), s, "cucumber")
    b.add(
        "stem",
        frustum(
            0.004, 0.003, 0.0, 0.01, 6, rot=frame_z([1.0, 0, 0]), pos=(length / 2 - 0.004, 0, zc)
        ),
        "leaf",
        "stem",
    )
    b.grasps_along("body", (-0.32 * length, 0.0), (0.32 * length, 0.0), 4)


@generator("eggplant")
def eggplant(b: Builder) -> None:
    length, s = b.u(0.13, 0.16), b.u(0.026, 0.032)
    u = np.linspace(0.0, 0.92, 11)
    prof = np.where(
        u < 0.3,
        np.sqrt(np.clip(1 - ((0.3 - u) / 0.3) ** 2, 0.0, 1.0)),
        np.sqrt(np.clip(1 - ((u - 0.3) / 0.7) ** 2, 0.0, 1.0)),
    )
    prof[0] = 0.25
    zc = _lying_vegetable(b, length, prof, s, "eggplant")
    x_end = length / 2
    green = b.rgba("leaf")
    rc = s * prof[-1]
    b.add(
        "stem",
        frustum(
            rc * 1.1, 0.004, 0.0, 0.018, 10, rot=frame_z([1.0, 0, 0]), pos=(x_end - 0.008, 0, zc)
        ),
        "leaf",
        green,
    )
    b.add(
        "stem",
        frustum(
            0.004, 0.0035, 0.0, 0.02, 6, rot=frame_z([1.0, 0, 0.3]), pos=(x_end + 0.008, 0, zc)
        ),
        "leaf",
        green,
    )
    for f in (0.22, 0.4, 0.58):
        b.grasp("body", -length / 2 + f * length, 0.0, HALF_PI)


@generator("banana")
def banana(b: Builder) -> None:
    rad, arc, s = b.u(0.12, 0.17), b.u(0.15, 0.185), b.u(0.016, 0.019)
    phi = np.linspace(-arc / rad / 2, arc / rad / 2, 7)
    pts = np.stack([rad * np.sin(phi), rad * (1 - np.cos(phi))], axis=1)
    u = np.linspace(-1.0, 1.0, 7)
    radii = s * np.sqrt(np.clip(1 - np.abs(u) ** 2.5, 0.12, 1.0))
    zc = 0.8 * s
    b.add("body", lying_path(pts, radii, zc), "fruit", "banana")
    end = pts[-1]
    d = np.array([np.cos(phi[-1]), np.sin(phi[-1]), 0.25])
    b.add(
        "stem",
        frustum(0.005, 0.004, 0.0, 0.022, 6, rot=frame_z(d), pos=(end[0], end[1], zc)),
        "leaf",
        "stem",
    )
    b.add(
        "stem", ellipsoid((0.004, 0.004, 0.004), (pts[0][0], pts[0][1], zc), 6, 4), "leaf", "stem"
    )
    for k in (1, 2, 3, 4, 5):
        b.grasp("body", pts[k][0], pts[k][1], phi[k] + HALF_PI)
