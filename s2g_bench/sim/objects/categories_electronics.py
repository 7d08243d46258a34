"""Electronics: remotes, phones, mice, headphones and cameras, mostly lying flat."""

from __future__ import annotations

import numpy as np

from s2g_bench.sim.objects.builder import Builder
from s2g_bench.sim.objects.categories import (
    HALF_PI,
    across_x,
    bar_x,
    generator,
)
from s2g_bench.sim.objects.primitives import (
    box,
    capsule_chain,
    cylinder,
    ellipsoid,
    hull,
    rot_x,
)


@generator("remote_control")
def remote_control(b: Builder) -> None:
    length, w, h = b.u(0.14, 0.19), b.u(0.04, 0.052), b.u(0.018, 0.024)
    b.add("body", bar_x(-length / 2, length / 2, w, h, chamfer=0.3), "plastic", "dark")
    keys = b.rgba("plastic")
    for i in range(4):
        for j in (-1, 0, 1):
            c = (-0.25 * length + i * 0.016, j * 0.011, h + 0.001)
            b.add("buttons", box((0.009, 0.007, 0.004), c), "rubber", keys)
    b.add(
        "buttons",
        cylinder(0.0055, h - 0.001, h + 0.003, 10, pos=(0.33 * length, 0, 0)),
        "rubber",
        keys,
    )
    across_x(b, "body", length, 4)


@generator("cellular_telephone")
def cellular_telephone(b: Builder) -> None:
    length, w, h = b.u(0.12, 0.15), b.u(0.058, 0.067), b.u(0.018, 0.021)
    b.add("body", bar_x(-length / 2, length / 2, w, h, chamfer=0.35), "plastic", "dark")
    b.add("screen", box((0.85 * length, 0.82 * w, 0.0012), (0, 0, h + 0.0004)), "glass", "screen")
    across_x(b, "body", length)


@generator("computer_mouse")
def computer_mouse(b: Builder) -> None:
    length, w, h = b.u(0.1, 0.12), b.u(0.055, 0.064), b.u(0.034, 0.042)
    shell = b.rgba("dark")
    b.add(
        "body",
        ellipsoid((length / 2, w / 2, h), (0, 0, 0), 16, 7, cut_bottom=0.0),
        "plastic",
        shell,
    )
    cap = ellipsoid(
        (length / 2 * 1.01, w / 2 * 1.01, h * 1.025), (0, 0, 0), 16, 7, cut_bottom=0.0
    ).vertices
    front = cap[(cap[:, 0] > 0.08 * length) & (cap[:, 2] > 0.55 * h)]
    b.add("buttons", hull(np.concatenate([front, front * [1, 1, 0.97]])), "plastic", shell)
    zw = h * np.sqrt(1 - 0.25**2) * 1.02
    b.add(
        "wheel",
        cylinder(0.0055, -0.002, 0.002, 10, rot=rot_x(HALF_PI), pos=(0.25 * length, 0, zw - 0.002)),
        "rubber",
        "grip",
    )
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
        b.add(
            "ear_cup",
            cylinder(rc * 0.8, hc - 0.001, hc + 0.006, 14, pos=(s * rb, 0, 0)),
            "foam",
            cups * [0.7, 0.7, 0.7, 1.0],
        )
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
    b.add(
        "lens",
        [
            cylinder(rl, 0.0, ll, 16, rot=rot_x(HALF_PI), pos=(xl, -d / 2 + 0.002, 0.45 * h)),
            cylinder(
                rl * 0.8,
                ll - 0.001,
                ll + 0.002,
                14,
                rot=rot_x(HALF_PI),
                pos=(xl, -d / 2 + 0.002, 0.45 * h),
            ),
        ],
        "glass",
        body * [0.6, 0.6, 0.6, 1],
    )
    b.add(
        "button", cylinder(0.005, h - 0.001, h + 0.005, 10, pos=(0.3 * w, 0, 0)), "metal", "metal"
    )
    for x in (-0.38 * w, -0.3 * w, 0.4 * w):
        b.grasp("body", x, 0.0, HALF_PI)
    b.grasp("lens", xl, -d / 2 - ll / 2, 0.0)
