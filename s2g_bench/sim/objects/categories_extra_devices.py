"""Extra train-only categories: calculator, stopwatch, yo-yo, gamepad, lock, clock, tape measure."""

from __future__ import annotations

import numpy as np

from s2g_bench.sim.objects.builder import Builder
from s2g_bench.sim.objects.categories import (
    HALF_PI,
    across_x,
    around,
    bar_x,
    generator,
    lying_path,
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
    loft_along,
    revolve,
    rot_x,
    rot_y,
    rot_z,
    rounded_rect_polygon,
)


@generator("calculator")
def calculator(b: Builder) -> None:
    length, w, h = b.u(0.11, 0.15), b.u(0.06, 0.068), b.u(0.019, 0.023)
    colour = b.rgba("dark")
    b.add("body", bar_x(-length / 2, length / 2, w, h, chamfer=0.3), "plastic", colour)
    # Keys share the body's look: a 5 x 4 grid over the lower two thirds.
    kx, ky = 0.62 * length / 5, 0.8 * w / 4
    for i in range(5):
        for j in range(4):
            c = (-0.45 * length + (i + 0.5) * kx, (j - 1.5) * ky, h + 0.0005)
            b.add("body", box((0.7 * kx, 0.7 * ky, 0.003), c), "plastic", colour)
    ls = b.u(0.18, 0.24) * length
    b.add(
        "screen",
        box((ls, 0.78 * w, 0.0014), (0.44 * length - ls / 2, 0.0, h + 0.0005)),
        "glass",
        "screen",
    )
    across_x(b, "body", length, 4)


@generator("stopwatch")
def stopwatch(b: Builder) -> None:
    r, h = b.u(0.026, 0.031), b.u(0.019, 0.024)
    b.add(
        "body",
        revolve([0.93 * r, r, r, 0.88 * r], [0.0, 0.003, h - 0.005, h], 24),
        "plastic",
        "dark",
    )
    rs, rk, lk = b.u(0.0025, 0.0032), b.u(0.0042, 0.0052), b.u(0.004, 0.006)
    metal = b.rgba("metal")
    knurl = circle_polygon(12)
    b.add(
        "crown",
        [
            loft_along(knurl, [r - 0.002, r + 0.004], [rs, rs], rot=LYING_X, pos=(0, 0, h / 2)),
            loft_along(
                knurl, [r + 0.004, r + 0.004 + lk], [rk, rk], rot=LYING_X, pos=(0, 0, h / 2)
            ),
        ],
        "metal",
        metal,
    )
    for a in (-0.9, 0.9):  # the lap and reset pushers beside the crown
        rot = rot_z(a) @ LYING_X
        b.add(
            "crown",
            loft_along(knurl, [r - 0.002, r + 0.005], [0.0025, 0.0025], rot=rot, pos=(0, 0, h / 2)),
            "metal",
            metal,
        )
    around(b, "body", 4, phase=np.pi / 8)


@generator("yo_yo")
def yo_yo(b: Builder) -> None:
    # Lies on one face: a yo-yo on its rim would roll away.
    r, hh, gap = b.u(0.026, 0.031), b.u(0.014, 0.018), b.u(0.003, 0.005)
    radii = [0.8 * r, 0.97 * r, r, 0.92 * r]
    zs = np.array([0.0, 0.3, 0.7, 1.0]) * hh
    colour = b.rgba("plastic")
    b.add("body", revolve(radii, zs, 20), "plastic", colour)
    b.add("body", revolve(radii[::-1], 2 * hh + gap - zs[::-1], 20), "plastic", colour)
    ra = b.u(0.003, 0.0045)
    b.add("axle", cylinder(ra, hh - 0.001, hh + gap + 0.001, 10), "metal", "metal")
    around(b, "body", 3)


@generator("game_controller")
def game_controller(b: Builder) -> None:
    length, w, h = b.u(0.1, 0.118), b.u(0.05, 0.058), b.u(0.024, 0.029)
    shell = b.rgba("dark")
    e = 0.008
    b.add(
        "body",
        loft_along(
            rounded_rect_polygon(w, h, 0.4 * h) + [0.0, h / 2],
            [-length / 2 - e, -length / 2, length / 2, length / 2 + e],
            [0.8, 1.0, 1.0, 0.8],
            rot=LYING_X,
        ),
        "plastic",
        shell,
    )
    for x, y in ((-0.15 * length, -0.012), (0.15 * length, -0.012)):
        b.add("body", cylinder(0.0065, h - 0.002, h + 0.007, 10, pos=(x, y, 0)), "plastic", shell)
    xd = -0.32 * length
    b.add(
        "body",
        [box((0.016, 0.005, 0.004), (xd, 0.008, h)), box((0.005, 0.016, 0.004), (xd, 0.008, h))],
        "plastic",
        shell,
    )
    for dx, dy in ((0.0, 0.006), (0.0, -0.006), (0.006, 0.0), (-0.006, 0.0)):
        c = (0.32 * length + dx, 0.008 + dy, 0.0)
        b.add("body", cylinder(0.0025, h - 0.001, h + 0.002, 8, pos=c), "plastic", shell)
    r, reach, splay = b.u(0.016, 0.019), b.u(0.05, 0.062), b.u(0.12, 0.2)
    grip = shell * [0.75, 0.75, 0.75, 1.0]
    for s in (-1.0, 1.0):
        root = np.array([s * 0.34 * length, 0.002])
        tip = root + reach * np.array([s * np.sin(splay), -np.cos(splay)])
        pts = np.stack([root, (root + tip) / 2 + [s * 0.004, 0.0], tip])
        b.add("grip", lying_path(pts, [r, r, 0.92 * r], 0.8 * r), "rubber", grip)
        rt = 0.92 * r
        b.add(
            "grip",
            ellipsoid((rt, rt, rt), (tip[0], tip[1], 0.8 * r), 12, 7, cut_bottom=-0.8 * r / rt),
            "rubber",
            grip,
        )
        b.grasps_along("grip", tuple(pts[1]), tuple(tip), 3)
    b.grasps_along("body", (-0.06 * length, 0.0), (0.06 * length, 0.0), 3)


@generator("padlock")
def padlock(b: Builder) -> None:
    lb, wb, t = b.u(0.035, 0.05), b.u(0.038, 0.054), b.u(0.026, 0.032)
    b.add("body", bar_x(-lb / 2, lb / 2, wb, t, chamfer=0.15), "metal", "plastic")
    rs, ws, lg = b.u(0.0045, 0.0055), wb * b.u(0.55, 0.68), b.u(0.012, 0.028)
    # Lying flat, the shackle floats at mid-thickness; high enough that it stands 1.8 cm tall.
    zs = max(t / 2, 0.0145)
    x1 = lb / 2
    arc = np.linspace(-HALF_PI, HALF_PI, 7)
    path = np.concatenate(
        [
            [[x1 - 0.004, -ws / 2]],
            np.stack([x1 + lg + ws / 2 * np.cos(arc), ws / 2 * np.sin(arc)], axis=1),
            [[x1 - 0.004, ws / 2]],
        ]
    )
    pts = np.column_stack([path, np.full(len(path), zs)])
    b.add("shackle", capsule_chain(pts, rs, segments=10), "metal", "metal")
    b.grasps_along("body", (-0.25 * lb, 0.0), (0.2 * lb, 0.0), 3)
    for x in (x1 + 0.012, x1 + max(lg, 0.012) + 0.15 * ws):  # around both legs
        b.grasp("shackle", x, 0.0, HALF_PI, z=zs)
    b.grasp("shackle", x1 + lg + ws / 2, 0.0, 0.0)


@generator("alarm_clock")
def alarm_clock(b: Builder) -> None:
    r, d, lift = b.u(0.034, 0.044), b.u(0.034, 0.046), b.u(0.006, 0.012)
    zc = lift + r
    b.add(
        "body",
        revolve(
            [0.93 * r, r, r, 0.93 * r],
            [-d / 2, -d / 2 + 0.003, d / 2 - 0.003, d / 2],
            24,
            rot=rot_x(HALF_PI),
            pos=(0, 0, zc),
        ),
        "metal",
        "plastic",
    )
    rb, tilt = b.u(0.016, min(0.022, d / 2 + 0.002)), b.u(0.5, 0.7)
    metal = b.rgba("metal")
    centre = np.array([0.0, 0.0, zc])
    for s in (-1.0, 1.0):
        axis = np.array([np.sin(s * tilt), 0.0, np.cos(s * tilt)])
        base = centre + (r + 0.006) * axis
        b.add(
            "bell",
            [
                ellipsoid((rb, rb, 0.85 * rb), base, 14, 6, cut_bottom=0.0, rot=rot_y(s * tilt)),
                capsule(centre + (r - 0.004) * axis, base + 0.004 * axis, 0.0025, 8),
            ],
            "metal",
            metal,
        )
    feet = b.rgba("dark_metal")
    for s in (-1.0, 1.0):
        x = s * 0.6 * r
        z_top = zc - np.sqrt(r**2 - x**2) + 0.004  # reaches into the case
        b.add(
            "leg",
            frustum(1.0, 0.7, 0.0, z_top, 12, scale=(0.006, 0.42 * d), pos=(x, 0.0, 0.0)),
            "metal",
            feet,
        )
    b.grasps_along("body", (-0.3 * r, 0.0), (0.3 * r, 0.0), 3)


@generator("tape_measure")
def tape_measure(b: Builder) -> None:
    # Stands on its flat base like a real one, the tape's tab at the front bottom.
    lx, hz, d = b.u(0.055, 0.072), b.u(0.055, 0.07), b.u(0.032, 0.045)
    hx, cr, cf = lx / 2, 0.32 * min(lx, hz), 0.12 * min(lx, hz)
    q = np.linspace(0.0, HALF_PI, 4)
    rear_top = np.stack([-hx + cr - cr * np.sin(q), hz - cr + cr * np.cos(q)], axis=1)
    rear_bottom = np.stack([-hx + cr - cr * np.cos(q), cr - cr * np.sin(q)], axis=1)
    outline = np.concatenate(
        [[[hx - 0.003, 0.0], [hx, 0.003], [hx, hz - cf], [hx - cf, hz]], rear_top, rear_bottom]
    )
    colour = b.rgba("plastic")
    e = 0.003
    b.add(
        "body",
        loft_along(
            outline,
            [-d / 2, -d / 2 + e, d / 2 - e, d / 2],
            [0.92, 1.0, 1.0, 0.92],
            rot=rot_x(HALF_PI),
        ),
        "plastic",
        colour,
    )
    b.add(
        "body",
        [
            box((0.012, 0.01, 0.005), (0.2 * lx, 0.0, hz + 0.0015)),  # lock button
            box((0.5 * lx, 0.0024, 0.55 * hz), (-0.05 * lx, d / 2 + 0.0007, 0.55 * hz)),  # clip
        ],
        "plastic",
        colour,
    )
    tw, zt = b.u(0.019, 0.026), b.u(0.004, 0.006)
    metal = b.rgba("metal")
    b.add(
        "tab",
        [
            box((0.011, tw, 0.0012), (hx + 0.0045, 0.0, zt)),
            box((0.0015, tw + 0.002, zt + 0.004), (hx + 0.01, 0.0, (zt + 0.004) / 2 + 0.0005)),
        ],
        "metal",
        metal,
    )
    b.grasps_along("body", (-0.25 * lx, 0.0), (0.05 * lx, 0.0), 3)
    b.grasp("body", 0.0, 0.0, 0.0)
