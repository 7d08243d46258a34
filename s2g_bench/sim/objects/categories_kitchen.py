"""Drinkware, containers and cookware: hollow walls are rings of convex hexahedra."""

from __future__ import annotations

import numpy as np

from s2g_bench.sim.objects.builder import Builder
from s2g_bench.sim.objects.categories import (
    around,
    bar_x,
    c_handle,
    c_handle_grasps,
    generator,
)
from s2g_bench.sim.objects.primitives import (
    capsule_chain,
    cylinder,
    ellipsoid,
    frame_z,
    frustum,
    hexahedron,
    wall,
)


def _open_vessel(
    b: Builder, part: str, material: str, rgba, r0: float, r1: float, h: float, t: float, n=12
) -> None:
    """A base disc and a tapered wall from outer radius ``r0`` (bottom) to ``r1`` (top)."""
    b.add(part, cylinder(r0, 0.0, 0.007, n), material, rgba)
    b.add(part, wall((r0 - t, r0), (r1 - t, r1), 0.005, h, n), material, rgba)


@generator("mug")
def mug(b: Builder) -> None:
    r, h, t = b.u(0.032, 0.043), b.u(0.08, 0.105), b.u(0.005, 0.008)
    colour = b.rgba("ceramic")
    _open_vessel(b, "body", "ceramic", colour, r, r, h, t)
    reach, hr = b.u(0.024, 0.032), b.u(0.005, 0.0065)
    z_hi, z_lo = h - b.u(0.012, 0.02), b.u(0.016, 0.03)
    b.add("handle", c_handle(r - t / 2, z_lo, z_hi, reach, hr), "ceramic", colour)
    c_handle_grasps(b, "handle", r - t / 2, reach)
    around(b, "body", 3, z=h - 0.015, phase=np.pi / 6)


@generator("cup")
def cup(b: Builder) -> None:
    r0, r1, h, t = b.u(0.022, 0.028), b.u(0.03, 0.036), b.u(0.075, 0.105), 0.003
    colour = b.rgba("plastic")
    _open_vessel(b, "body", "plastic", colour, r0, r1, h, t)
    rt, rh = b.u(0.009, 0.012), b.u(0.007, 0.01)
    rim_in = r1 - t - 0.0005
    b.add(
        "rim",
        wall((rim_in, rim_in + rt), (rim_in, rim_in + rt), h - rh, h, 12),
        "plastic",
        b.rgba("ceramic"),
    )
    b.grasps_around("rim", rim_in + rt / 2, 5)
    around(b, "body", 3, z=h - rh - 0.008)


@generator("bowl")
def bowl(b: Builder) -> None:
    r0, r1, h, t = b.u(0.045, 0.055), b.u(0.062, 0.08), b.u(0.05, 0.07), b.u(0.005, 0.007)
    colour = b.rgba("ceramic")
    _open_vessel(b, "body", "ceramic", colour, r0, r1, h, t, n=14)
    rt, rh = b.u(0.009, 0.012), b.u(0.008, 0.012)
    rim_in = r1 - t - 0.001
    b.add(
        "rim",
        wall((rim_in, rim_in + rt), (rim_in, rim_in + rt), h - rh, h + 0.002, 14),
        "ceramic",
        colour,
    )
    b.grasps_around("rim", rim_in + rt / 2, 6)


@generator("bottle")
def bottle(b: Builder) -> None:
    rb, hb, hs = b.u(0.028, 0.036), b.u(0.1, 0.14), b.u(0.025, 0.04)
    rn, hn, hc = b.u(0.011, 0.015), b.u(0.03, 0.05), b.u(0.012, 0.018)
    rc = rn + b.u(0.0015, 0.003)
    glass = b.rgba("glass")
    b.add("body", [cylinder(rb, 0.0, hb, 16), frustum(rb, rn, hb, hb + hs, 16)], "glass", glass)
    top = hb + hs + hn
    b.add("neck", cylinder(rn, hb + hs - 0.004, top, 12), "glass", glass)
    b.add("cap", cylinder(rc, top, top + hc, 12), "plastic", b.rgba("plastic"))
    around(b, "neck", 3)
    around(b, "cap", 2)


@generator("water_bottle")
def water_bottle(b: Builder) -> None:
    rb, hb, hs = b.u(0.03, 0.036), b.u(0.14, 0.18), b.u(0.01, 0.02)
    rn, hc = b.u(0.02, 0.026), b.u(0.025, 0.035)
    rc = rn + 0.002
    b.add(
        "body",
        [cylinder(rb, 0.0, hb, 16), frustum(rb, rn, hb, hb + hs, 16)],
        "plastic",
        b.rgba("plastic"),
    )
    top = hb + hs
    cap = b.rgba("dark")
    b.add("cap", cylinder(rc, top - 0.002, top + hc, 14), "plastic", cap)
    loop = np.array(
        [
            [-0.01, 0.0, top + hc - 0.004],
            [-0.006, 0, top + hc + 0.008],
            [0.006, 0, top + hc + 0.008],
            [0.01, 0.0, top + hc - 0.004],
        ]
    )
    b.add("cap", capsule_chain(loop, 0.003, segments=6), "plastic", cap)
    around(b, "cap", 3, z=top + hc - 0.012)


@generator("wine_glass")
def wine_glass(b: Builder) -> None:
    rf, rs, hs = b.u(0.03, 0.037), b.u(0.0035, 0.005), b.u(0.05, 0.075)
    ra, rb, hb = b.u(0.012, 0.018), b.u(0.03, 0.034), b.u(0.07, 0.09)
    rc, t = rb - b.u(0.0, 0.004), 0.0028
    glass = b.rgba("glass", 0.02)
    b.add(
        "base", [cylinder(rf, 0.0, 0.005, 16), frustum(0.012, rs, 0.005, 0.012, 10)], "glass", glass
    )
    z0 = 0.005 + hs
    b.add("stem", cylinder(rs, 0.004, z0 + 0.004, 10), "glass", glass)
    zb = z0 + 0.45 * hb
    b.add("bowl", frustum(rs, ra, z0, z0 + 0.01, 12), "glass", glass)
    b.add("bowl", wall((ra - t, ra), (rb - t, rb), z0 + 0.008, zb, 12), "glass", glass)
    b.add("bowl", wall((rb - t, rb), (rc - t, rc), zb, z0 + hb, 12), "glass", glass)
    around(b, "bowl", 3, z=z0 + hb - 0.015)


@generator("can")
def can(b: Builder) -> None:
    r, h = b.u(0.026, 0.034), b.u(0.07, 0.125)
    metal = b.rgba("plastic", 0.08)
    b.add(
        "body",
        [frustum(r - 0.003, r, 0.0, 0.005, 18), cylinder(r, 0.005, h - 0.004, 18)],
        "metal",
        metal,
    )
    b.add("lid", cylinder(r - 0.002, h - 0.0045, h, 18), "metal", b.rgba("metal"))
    around(b, "body", 3)


@generator("jar")
def jar(b: Builder) -> None:
    r, h, hl = b.u(0.03, 0.04), b.u(0.07, 0.12), b.u(0.013, 0.02)
    rl = min(r * b.u(0.8, 0.92), 0.031)
    glass = b.rgba("glass", 0.02)
    b.add(
        "body",
        [
            cylinder(r, 0.0, h - 0.012, 16),
            frustum(r, rl, h - 0.012, h - 0.004, 16),
            cylinder(rl, h - 0.0045, h + 0.002, 16),
        ],
        "glass",
        glass,
    )
    b.add("lid", cylinder(rl + 0.003, h, h + hl, 16), "metal", b.rgba("plastic"))
    around(b, "lid", 3)
    around(b, "body", 2, z=h - 0.018)


@generator("kettle")
def kettle(b: Builder) -> None:
    rb, rt, h = b.u(0.058, 0.068), b.u(0.04, 0.048), b.u(0.1, 0.13)
    body = b.rgba("metal")
    b.add("body", frustum(rb, rt, 0.0, h, 16), "metal", body)
    b.add(
        "lid",
        [cylinder(rt * 0.85, h - 0.002, h + 0.008, 14), cylinder(0.009, h + 0.007, h + 0.022, 8)],
        "metal",
        body,
    )
    d = np.array([np.cos(0.8), 0.0, np.sin(0.8)])
    b.add(
        "spout",
        frustum(
            0.013, 0.007, 0.0, b.u(0.05, 0.06), 10, rot=frame_z(d), pos=(rb * 0.7, 0.0, h * 0.3)
        ),
        "metal",
        body,
    )
    hh, hr, span = b.u(0.04, 0.05), b.u(0.0075, 0.0095), rt * 0.75
    t = np.linspace(0.0, np.pi, 7)
    arc = np.stack([np.zeros(7), span * np.cos(t), h + hh * np.sin(t) - 0.004], axis=1)
    b.add("handle", capsule_chain(arc, hr), "plastic", b.rgba("dark"))
    for yy in (0.0, -0.3 * span, 0.3 * span):
        b.grasp("handle", 0.0, yy, 0.0)


@generator("teapot")
def teapot(b: Builder) -> None:
    r, hz = b.u(0.048, 0.058), b.u(0.045, 0.055)
    colour = b.rgba("ceramic")
    zc = 0.85 * hz
    b.add(
        "body",
        ellipsoid((r, r, hz), (0, 0, zc), 16, 9, cut_bottom=-0.85, cut_top=0.8),
        "ceramic",
        colour,
    )
    z_top, r_top = zc + 0.8 * hz, 0.6 * r
    b.add(
        "lid",
        ellipsoid((r_top, r_top, 0.014), (0, 0, z_top - 0.001), 14, 5, cut_bottom=0.0),
        "ceramic",
        colour,
    )
    kr = b.u(0.008, 0.01)
    b.add("knob", cylinder(kr, z_top + 0.01, z_top + 0.03, 10), "ceramic", colour)
    d = np.array([np.cos(0.7), 0.0, np.sin(0.7)])
    b.add(
        "spout",
        frustum(
            0.013, 0.007, 0.0, b.u(0.05, 0.058), 10, rot=frame_z(d), pos=(0.75 * r, 0.0, 0.55 * hz)
        ),
        "ceramic",
        colour,
    )
    reach, hr = b.u(0.025, 0.03), b.u(0.0055, 0.007)
    x0 = -0.82 * r
    b.add(
        "handle",
        c_handle(x0, zc - 0.35 * hz, zc + 0.55 * hz, reach, hr, side=-1.0),
        "ceramic",
        colour,
    )
    c_handle_grasps(b, "handle", x0, reach, side=-1.0)
    around(b, "knob", 2)


@generator("pitcher")
def pitcher(b: Builder) -> None:
    r, h, t = b.u(0.033, 0.044), b.u(0.13, 0.18), 0.005
    colour = b.rgba("ceramic")
    _open_vessel(b, "body", "ceramic", colour, r, r, h, t)
    sp = b.u(0.014, 0.02)
    corners = [
        [r - t, -0.01, h - 0.025],
        [r, -0.01, h - 0.025],
        [r, 0.01, h - 0.025],
        [r - t, 0.01, h - 0.025],
        [r - t, -0.016, h + 0.003],
        [r + sp, -0.016, h + 0.003],
        [r + sp, 0.016, h + 0.003],
        [r - t, 0.016, h + 0.003],
    ]
    b.add("spout", hexahedron(np.array(corners)), "ceramic", colour)
    reach, hr = b.u(0.028, 0.036), b.u(0.006, 0.0075)
    x0 = -(r - t / 2)
    b.add("handle", c_handle(x0, 0.03, h - 0.02, reach, hr, side=-1.0), "ceramic", colour)
    c_handle_grasps(b, "handle", x0, reach, side=-1.0)
    around(b, "body", 2, z=h - 0.015, phase=np.pi / 4)


def _pan(b: Builder, r: float, hw: float, flare: float, handle_z: float) -> None:
    t = 0.004
    body = b.rgba("dark_metal")
    rb = r - flare
    b.add("body", cylinder(rb, 0.0, 0.005, 16), "metal", body)
    b.add("body", wall((rb - t, rb), (r - t, r), 0.002, hw, 14), "metal", body)
    length = min(b.u(0.07, 0.085), 0.195 - 2 * r)
    w, hh = b.u(0.018, 0.024), b.u(0.016, 0.02)
    b.add("handle", bar_x(r - 0.006, r + length, w, hh, z0=handle_z), "wood", b.rgba("wood"))
    b.grasps_along("handle", (r + 0.018, 0.0), (r + length - 0.01, 0.0), 4)


@generator("frying_pan")
def frying_pan(b: Builder) -> None:
    r, hw = b.u(0.052, 0.062), b.u(0.025, 0.035)
    _pan(b, r, hw, b.u(0.006, 0.01), b.u(0.012, 0.017))


@generator("saucepan")
def saucepan(b: Builder) -> None:
    r, hw = b.u(0.045, 0.055), b.u(0.055, 0.075)
    _pan(b, r, hw, 0.0, hw - b.u(0.025, 0.035))


@generator("salt_shaker")
def salt_shaker(b: Builder) -> None:
    r, h = b.u(0.017, 0.024), b.u(0.055, 0.085)
    rt = r * b.u(0.85, 1.0)
    b.add("body", frustum(r, rt, 0.0, h, 14), "glass", b.rgba("glass", 0.02))
    band, dome = b.u(0.014, 0.02), b.u(0.006, 0.01)
    metal = b.rgba("metal")
    b.add(
        "cap",
        [
            cylinder(rt + 0.001, h - 0.002, h + band, 14),
            ellipsoid(
                (rt + 0.001, rt + 0.001, dome), (0, 0, h + band - 0.001), 14, 4, cut_bottom=0.0
            ),
        ],
        "metal",
        metal,
    )
    around(b, "body", 2, z=h - 0.012)
    around(b, "cap", 2, z=h + band - 0.008)
