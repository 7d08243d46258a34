"""Extra train-only categories: toy cars, pastries, frisbees, rolling pins, corn, boards, globes."""

from __future__ import annotations

import numpy as np

from s2g_bench.sim.objects.builder import Builder
from s2g_bench.sim.objects.categories import (
    HALF_PI,
    across_x,
    bar_x,
    generator,
    lying_hull,
    lying_path,
)
from s2g_bench.sim.objects.primitives import (
    ConvexPiece,
    capsule,
    capsule_chain,
    circle_polygon,
    cylinder,
    ellipsoid,
    frustum,
    hull,
    loft_along,
    prism,
    rot_z,
    rounded_rect_polygon,
    wall,
)

# Colours no shared palette has (RGB in [0, 1]).
_BAKED = [(0.84, 0.6, 0.3), (0.76, 0.5, 0.22), (0.9, 0.7, 0.4)]
_GLAZE = [(0.86, 0.64, 0.38), (0.38, 0.22, 0.13), (0.95, 0.62, 0.72), (0.95, 0.9, 0.82)]
_KERNEL = [(0.98, 0.84, 0.3), (0.95, 0.76, 0.2), (0.98, 0.9, 0.5)]
_HUSK = [(0.7, 0.78, 0.42), (0.56, 0.68, 0.34), (0.84, 0.82, 0.56)]
_GLOBE = [(0.22, 0.42, 0.74), (0.18, 0.52, 0.62), (0.82, 0.74, 0.52), (0.14, 0.2, 0.42)]


def _colour(
    b: Builder, colours: list[tuple[float, float, float]], jitter: float = 0.04
) -> np.ndarray:
    """Like :meth:`Builder.rgba` for a palette of this module."""
    base = np.array(colours[min(int(b.u(0.0, len(colours))), len(colours) - 1)])
    rgb = np.clip(base + [b.u(-jitter, jitter) for _ in range(3)], 0.0, 1.0)
    return np.append(rgb, 1.0)


def _wheel(x: float, y: float, r: float, width: float, zc: float, n: int = 12) -> ConvexPiece:
    """A wheel about a y axis, squashed flat where it meets the table so it cannot roll."""
    circle = circle_polygon(n, phase=np.pi / n)
    pts = [
        np.column_stack(
            [x + r * circle[:, 0], np.full(n, yy), np.maximum(zc + r * circle[:, 1], 0)]
        )
        for yy in (y - width / 2, y + width / 2)
    ]
    return hull(np.concatenate(pts))


@generator("toy_car")
def toy_car(b: Builder) -> None:
    length, w = b.u(0.08, 0.13), b.u(0.042, 0.056)
    rw = min(b.u(0.011, 0.015), 0.14 * length)
    hb, hc, tw = b.u(0.014, 0.02), b.u(0.012, 0.018), b.u(0.007, 0.01)
    z0 = 0.55 * rw  # ground clearance: the wheels carry the body
    zt = z0 + hb
    colour = b.rgba("plastic")
    b.add("body", bar_x(-length / 2, length / 2, w, hb, z0=z0, chamfer=0.3), "plastic", colour)
    rear, front = -0.36 * length, 0.2 * length
    cabin = [
        [x, s * hw, z]
        for x, hw, z in (
            (rear, 0.44 * w, zt - 0.002),
            (front, 0.44 * w, zt - 0.002),
            (rear + 0.1 * length, 0.37 * w, zt + hc),
            (front - 0.16 * length, 0.37 * w, zt + hc),
        )
        for s in (-1.0, 1.0)
    ]
    b.add("body", hull(np.array(cabin)), "plastic", colour)
    tyre = b.rgba("dark_metal")
    xw, yw = length / 2 - rw - 0.004, w / 2 - tw / 2 + 0.001
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            b.add("wheel", _wheel(sx * xw, sy * yw, rw, tw, 0.9 * rw), "rubber", tyre)
    xc = (rear + front) / 2 - 0.03 * length
    b.grasps_along("body", (xc - 0.08 * length, 0.0), (xc + 0.08 * length, 0.0), 3)


@generator("croissant")
def croissant(b: Builder) -> None:
    rad, half, s = b.u(0.034, 0.045), b.u(1.25, 1.6), b.u(0.019, 0.025)
    phi = np.linspace(-half, half, 9)
    pts = np.stack([rad * np.sin(phi), rad * (1 - np.cos(phi))], axis=1)
    u = np.linspace(-1.0, 1.0, 9)
    ridges = np.where(np.arange(9) % 2 == 0, 1.0, 0.9)  # the rolled layers
    radii = s * (0.32 + 0.68 * (1 - u**2)) * ridges
    b.add("body", lying_path(pts, radii, 0.55 * s), "fruit", _colour(b, _BAKED))
    for k in (2, 3, 4, 5, 6):
        b.grasp("body", pts[k][0], pts[k][1], phi[k] + HALF_PI)


@generator("frisbee")
def frisbee(b: Builder) -> None:
    # Lies cup up, as a frisbee left on a table often does: a top-down gripper can only reach
    # inside the rim this way; the plate covers it the other way up.
    r, hr, t = b.u(0.085, 0.097), b.u(0.026, 0.032), b.u(0.01, 0.013)
    colour = b.rgba("plastic")
    b.add("body", frustum(0.8 * r, r - t + 0.001, 0.0, b.u(0.004, 0.006), 24), "plastic", colour)
    b.add("rim", wall((r - t, r - 0.002), (r - t, r), 0.001, hr, 24), "plastic", colour)
    b.grasps_around("rim", r - t / 2, 6)


@generator("rolling_pin")
def rolling_pin(b: Builder) -> None:
    lb, r = b.u(0.115, 0.135), b.u(0.022, 0.027)
    lh, rh = b.u(0.03, 0.038), b.u(0.011, 0.014)
    zc = 0.88 * r
    e = 0.006
    xs = [-lb / 2, -lb / 2 + e, lb / 2 - e, lb / 2]
    b.add("body", lying_hull(xs, [0.92 * r, r, r, 0.92 * r], zc, n=16), "wood", b.rgba("wood"))
    wood = b.rgba("wood")
    for s in (-1.0, 1.0):
        hx = s * (lb / 2 + np.array([-0.002, 0.004, 0.012, lh - 0.005, lh]))
        prof = rh * np.array([0.6, 0.75, 1.0, 1.0, 0.85])
        b.add("handle", lying_hull(hx, prof, zc, n=12), "wood", wood)
        for f in (0.5, 0.75):
            b.grasp("handle", s * (lb / 2 + f * lh), 0.0, HALF_PI)
    across_x(b, "body", lb)


def _flat_ring(
    major: float, a: float, c: float, zc: float, n: int = 14, m: int = 10
) -> list[ConvexPiece]:
    """A horizontal torus of elliptic section (``a`` radial, ``c`` vertical half-axes) cut flat
    at z = 0, as ``n`` hulls."""
    circle = circle_polygon(m, phase=np.pi / m)
    rho = major + a * circle[:, 0]
    z = np.maximum(zc + c * circle[:, 1], 0.0)
    t = 2.0 * np.pi * np.arange(n + 1) / n
    rings = [np.column_stack([rho * np.cos(tk), rho * np.sin(tk), z]) for tk in t]
    return [hull(np.concatenate(rings[k : k + 2])) for k in range(n)]


@generator("doughnut")
def doughnut(b: Builder) -> None:
    a = b.u(0.014, 0.018)
    major, c = a + b.u(0.013, 0.018), a * b.u(0.8, 0.92)
    b.add("body", _flat_ring(major, a, c, 0.85 * c), "fruit", _colour(b, _GLAZE))
    b.grasps_around("body", major, 6)


@generator("corn")
def corn(b: Builder) -> None:
    length, s = b.u(0.12, 0.145), b.u(0.02, 0.025)
    f = np.linspace(0.0, 1.0, 10)
    prof = np.maximum((1 - 0.4 * f**2) * np.sqrt(1 - f**8), 0.15)
    zc, x0 = 0.85 * s, -length / 2
    b.add("body", lying_hull(x0 + f * length, s * prof, zc, n=14), "fruit", _colour(b, _KERNEL))
    husk = _colour(b, _HUSK)
    xs = [x0 - 0.008, x0, x0 + 0.2 * length, x0 + 0.3 * length]
    b.add("husk", lying_hull(xs, s * np.array([0.55, 1.05, 1.07, 1.0]), zc, n=14), "leaf", husk)
    for a0 in (-0.5, 0.0, 0.5):
        a, lx, wy = a0 + b.u(-0.12, 0.12), b.u(0.018, 0.025), b.u(0.008, 0.012)
        centre = (x0 - 0.004 - lx * np.cos(a), -lx * np.sin(a), 0.0)
        leaf = ellipsoid((lx, wy, 0.004), centre, 10, 4, cut_bottom=0.0, rot=rot_z(a))
        b.add("husk", leaf, "leaf", husk)
    b.grasps_along("body", (x0 + 0.4 * length, 0.0), (x0 + 0.78 * length, 0.0), 4)


@generator("chopping_board")
def chopping_board(b: Builder) -> None:
    length, w, t = b.u(0.12, 0.14), b.u(0.09, 0.115), b.u(0.02, 0.026)
    lt, wt = b.u(0.03, 0.04), b.u(0.03, 0.042)
    wood = b.rgba("wood")
    board = rounded_rect_polygon(length, w, 0.015)
    b.add("body", loft_along(board, [0.0, t - 0.003, t], [1.0, 1.0, 0.97]), "wood", wood)
    tab = rounded_rect_polygon(lt + 0.004, wt, 0.35 * wt) + [length / 2 + lt / 2 - 0.002, 0.0]
    b.add("handle", prism(tab, 0.0, t), "wood", wood)
    b.grasps_along("handle", (length / 2 + 0.014, 0.0), (length / 2 + lt - 0.008, 0.0), 3)


@generator("globe")
def globe(b: Builder) -> None:
    r, hb, t = b.u(0.042, 0.055), b.u(0.026, 0.03), b.u(0.01, 0.012)
    rb = r + b.u(0.022, 0.028)
    ra, gap, post, tilt = b.u(0.005, 0.006), b.u(0.005, 0.008), b.u(0.006, 0.014), b.u(0.35, 0.45)
    rm = r + gap + ra  # the meridian arm's centreline radius
    zc = hb + post + rm * np.cos(tilt)
    centre = np.array([0.0, 0.0, zc])
    axis = np.array([np.sin(tilt), 0.0, np.cos(tilt)])
    side = np.array([-np.cos(tilt), 0.0, np.sin(tilt)])
    b.add("ball", ellipsoid((r, r, r), centre, 18, 11), "cardboard", _colour(b, _GLOBE))
    # A raised rim round a low floor: a solid disc this wide has no grasp (a chord's pads land
    # on it, a diameter's palm meets the ball), but jaws can straddle the rim outside the ball.
    hf = 0.005
    b.add(
        "base",
        [
            cylinder(rb - t + 0.001, 0.0, hf, 24),
            *wall((rb - t, rb), (rb - t, rb - 0.0015), 0.0, hb, 24),
        ],
        "wood",
        b.rgba("wood"),
    )
    # The half meridian from the top pole round the -x side to the bottom pole, with a knot at
    # its outermost point (phi = pi/2 + tilt, at the ball's centre height) where it is grasped.
    phi = np.concatenate(
        [np.linspace(0.0, HALF_PI + tilt, 6), np.linspace(HALF_PI + tilt, np.pi, 4)[1:]]
    )
    arc = centre + rm * (np.cos(phi)[:, None] * axis + np.sin(phi)[:, None] * side)
    metal = b.rgba("metal")
    b.add("stand", capsule_chain(arc, ra, segments=8), "metal", metal)
    foot = arc[-1]
    b.add(
        "stand", cylinder(0.007, hf - 0.001, foot[2], 12, pos=(foot[0], 0.0, 0.0)), "metal", metal
    )
    for sgn in (-1.0, 1.0):
        pin = capsule(centre + sgn * 0.9 * r * axis, centre + sgn * rm * axis, 0.0025)
        b.add("stand", pin, "metal", metal)
    for dphi in (0.0, -0.3, 0.3):
        p = centre + rm * (
            np.cos(HALF_PI + tilt + dphi) * axis + np.sin(HALF_PI + tilt + dphi) * side
        )
        b.grasp("stand", p[0], 0.0, HALF_PI, z=p[2])
    b.grasps_around("base", rb - t / 2, 6)
