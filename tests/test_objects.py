"""The object library: metadata, determinism, geometry, grasp annotations, MuJoCo physics.

Grasp widths and heights are re-measured here by ray casting against the pieces' triangles
(Moller-Trumbore), independently of the library's half-space line clipping.
"""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest

from s2g_bench.errors import ConfigError, UnknownObjectError
from s2g_bench.paths import asset_path
from s2g_bench.sim.objects import (
    Category,
    GraspAnnotation,
    ObjectInstance,
    add_to_spec,
    categories,
    category_info,
    find_category,
    load_categories,
    sample_instance,
)
from s2g_bench.sim.objects import primitives as P
from s2g_bench.sim.objects.builder import JAW_HEIGHT, JAW_OFFSET, PAD_HALF_WIDTH, PALM_REACH
from s2g_bench.sim.objects.categories import GENERATORS

ALL = categories()
LIBRARY = ALL
SEEDS = (0, 1, 2)


@pytest.fixture(scope="module")
def instances() -> dict[tuple[str, int], ObjectInstance]:
    return {(c, s): sample_instance(c, np.random.default_rng(s)) for c in LIBRARY for s in SEEDS}


# ----------------------------------------------------------------------------- metadata


def test_metadata_and_generators_agree():
    assert len(ALL) >= 40
    assert set(LIBRARY) == set(GENERATORS)
    raw = json.loads(asset_path("objects", "categories.json").read_text())
    assert raw["version"] == 1 and [c["name"] for c in raw["categories"]] == list(ALL)
    for info in load_categories():
        assert info.display_name and info.display_name == info.display_name.lower()
        assert set(info.grasp_parts) <= set(info.parts)
        assert info["display_name"] == info.display_name and info.get("missing", 7) == 7
        assert list(info.keys()) == list(raw["categories"][0])  # the JSON's order
        assert set(info.keys()) == set(info.__dataclass_fields__)


def test_one_record_for_the_library_and_the_speech_grammar():
    """A category made by hand (the grammar's tests) is the same record with defaults."""
    mug = Category("mug", "mug", ("coffee mug", "mug"), ("handle",))
    assert mug.parts == ("handle",) and mug.split == "seen" and mug.phrases == ("mug", "coffee mug")
    assert mug.spoken_names == mug.phrases
    assert load_categories() is load_categories()  # read once
    assert category_info("mug") in load_categories()


def test_spoken_names_are_unambiguous():
    owner: dict[str, str] = {}
    for info in load_categories():
        for spoken in {info.name.replace("_", " "), *info.spoken_names}:
            assert owner.setdefault(spoken, info.name) == info.name, spoken
            assert find_category(spoken.upper()) == info.name
    assert find_category("spaceship") is None


def test_split_is_about_70_30_and_spread_over_groups():
    seen, unseen = set(categories("seen")), set(categories("unseen"))
    assert not seen & unseen and seen | unseen == set(ALL)
    assert 0.65 <= len(seen) / len(ALL) <= 0.75
    groups = {i.group for i in load_categories()}
    for g in groups:  # every group keeps seen relatives; most groups hold out something
        members = [i for i in load_categories() if i.group == g]
        assert any(i.split == "seen" for i in members), g
    assert len({i.group for i in load_categories() if i.split == "unseen"}) >= len(groups) - 1


def test_unknown_names_raise():
    with pytest.raises(UnknownObjectError, match="mug"):
        category_info("spaceship")
    with pytest.raises(UnknownObjectError):
        sample_instance("spaceship", np.random.default_rng(0))
    with pytest.raises(ConfigError):
        categories("rare")  # type: ignore[arg-type]


# ----------------------------------------------------------------------------- primitives


def _polygon_area(n: int) -> float:
    return 0.5 * n * np.sin(2 * np.pi / n)  # regular n-gon inscribed in the unit circle


@pytest.mark.parametrize(
    ("piece", "volume", "rel"),
    [
        (lambda: P.box((0.1, 0.02, 0.03), (0.1, 0, 0), P.rot_z(0.4)), 0.1 * 0.02 * 0.03, 1e-9),
        (lambda: P.cylinder(0.03, 0.0, 0.1, 16), _polygon_area(16) * 0.03**2 * 0.1, 1e-9),
        (lambda: P.frustum(0.03, 0.0, 0.0, 0.1, 16), _polygon_area(16) * 0.03**2 * 0.1 / 3, 1e-9),
        (
            lambda: P.wall((0.03, 0.04), (0.03, 0.04), 0.0, 0.05, 12),
            _polygon_area(12) * (0.04**2 - 0.03**2) * 0.05,
            1e-9,
        ),
        # Curved shapes: the polygonal approximation converges to the closed form.
        (lambda: P.ellipsoid((0.03, 0.02, 0.04), rings=40, segments=64), 4e-5 * np.pi * 0.8, 5e-3),
        (
            lambda: P.capsule((0, 0, 0), (0.05, 0, 0.05), 0.01, 64, 24),
            np.pi * 1e-4 * np.hypot(0.05, 0.05) + 4 / 3 * np.pi * 1e-6,
            5e-3,
        ),
    ],
)
def test_primitive_volumes_match_closed_forms(piece, volume, rel):
    pieces = piece()
    pieces = pieces if isinstance(pieces, list) else [pieces]
    for pc in pieces:
        mesh = pc.to_trimesh()
        assert mesh.is_watertight and mesh.is_convex and pc.volume > 0
    assert sum(pc.volume for pc in pieces) == pytest.approx(volume, rel=rel)


def test_piece_validates_shapes():
    with pytest.raises(ConfigError):
        P.ConvexPiece(np.zeros((3, 3)), np.zeros((4, 3), dtype=np.int32))


# ----------------------------------------------------------------------------- per category


def _vertices(inst: ObjectInstance) -> np.ndarray:
    return np.concatenate([pc.vertices for pc in inst.pieces])


@pytest.mark.parametrize("category", LIBRARY)
def test_determinism(category, instances):
    a = instances[(category, 0)]
    b = sample_instance(category, np.random.default_rng(0))
    assert a.part_names == b.part_names and a.mass == b.mass
    for pa, pb in zip(a.pieces, b.pieces, strict=True):
        assert np.array_equal(pa.vertices, pb.vertices) and np.array_equal(pa.faces, pb.faces)
    for pa, pb in zip(a.parts, b.parts, strict=True):
        assert np.array_equal(pa.rgba, pb.rgba)
    assert [g.center.tolist() for g in a.grasps] == [g.center.tolist() for g in b.grasps]
    c = instances[(category, 1)]
    va, vc = _vertices(a), _vertices(c)
    assert va.shape != vc.shape or not np.allclose(va, vc)
    assert a.mass != c.mass
    assert any(not np.allclose(p.rgba, q.rgba) for p, q in zip(a.parts, c.parts, strict=True))


@pytest.mark.parametrize("category", LIBRARY)
def test_pieces_are_closed_convex_meshes(category, instances):
    for seed in SEEDS:
        for piece in instances[(category, seed)].pieces:
            assert piece.vertices.dtype == np.float64 and piece.vertices.shape[1] == 3
            assert piece.faces.dtype == np.int32 and len(piece.faces) <= 400
            mesh = piece.to_trimesh()
            assert mesh.is_watertight and mesh.is_winding_consistent
            assert mesh.is_convex
            assert piece.volume > 0
            assert mesh.convex_hull.volume == pytest.approx(piece.volume, rel=1e-6)


@pytest.mark.parametrize("category", LIBRARY)
def test_mass_friction_and_size(category, instances):
    info = category_info(category)
    lo, hi = info.mass_range_g
    grasped_parts = set()
    for seed in SEEDS:
        inst = instances[(category, seed)]
        assert set(inst.part_names) <= set(info.parts)
        assert lo <= inst.mass * 1000 <= hi
        assert sum(p.mass for p in inst.parts) == pytest.approx(inst.mass)
        assert all(0.7 <= p.friction <= 1.3 for p in inst.parts)
        v = _vertices(inst)
        ext = v.max(axis=0) - v.min(axis=0)
        assert ext[0] <= 0.20 and ext[1] <= 0.20 and ext[2] <= 0.25, ext
        assert v[:, 2].min() == pytest.approx(0.0, abs=1e-12)
        assert np.allclose((v.max(axis=0) + v.min(axis=0))[:2] / 2, 0.0, atol=1e-9)
        r = np.sqrt((v[:, :2] ** 2).sum(axis=1)).max()
        assert inst.footprint_radius == pytest.approx(r) and inst.height == pytest.approx(ext[2])
        grasped_parts |= {g.part for g in inst.grasps}
    assert grasped_parts and grasped_parts <= set(info.grasp_parts)


# ----------------------------------------------------------------------------- grasps


def _ray_hits(inst: ObjectInstance, origins: np.ndarray, dirs: np.ndarray, parts=None):
    """Per ray and piece, the [lo, hi] of ray parameters where the ray is inside the piece."""
    tris, owner = [], []
    for k, part in enumerate(inst.parts):
        for j, pc in enumerate(part.pieces):
            tris.append(pc.vertices[pc.faces])
            owner += [(k, j)] * len(pc.faces)
    tri = np.concatenate(tris)  # (T, 3, 3)
    keys = sorted(set(owner))
    col = np.array([keys.index(o) for o in owner])
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    p = np.cross(dirs[:, None, :], e2[None])  # (L, T, 3)
    det = np.einsum("ltk,tk->lt", p, e1)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inv = 1.0 / det
        s = origins[:, None, :] - tri[None, :, 0]
        u = np.einsum("ltk,ltk->lt", s, p) * inv
        q = np.cross(s, e1[None])
        v = np.einsum("lk,ltk->lt", dirs, q) * inv
        t = np.einsum("tk,ltk->lt", e2, q) * inv
        hit = (np.abs(det) > 1e-15) & (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9)
    lo = np.full((len(origins), len(keys)), np.inf)
    hi = np.full((len(origins), len(keys)), -np.inf)
    for c in range(len(keys)):
        if parts is not None and inst.parts[keys[c][0]].name not in parts:
            continue
        tc = np.where(hit[:, col == c], t[:, col == c], np.nan)
        lo[:, c] = np.nanmin(np.where(np.isnan(tc), np.inf, tc), axis=1)
        hi[:, c] = np.nanmax(np.where(np.isnan(tc), -np.inf, tc), axis=1)
    return lo, hi


def _runs(lo, hi):
    out = []
    for a, b in sorted((a, b) for a, b in zip(lo, hi, strict=True) if b > a + 1e-9):
        if out and a <= out[-1][1] + 1e-4:
            out[-1][1] = max(out[-1][1], b)
        else:
            out.append([a, b])
    return out


def _top(inst, xy, parts=None):
    o = np.array([[x, y, 1.0] for x, y in xy])
    lo, hi = _ray_hits(inst, o, np.tile([0.0, 0.0, -1.0], (len(o), 1)), parts)
    return np.array(
        [1.0 - r[0][0] if (r := _runs(lo[i], hi[i])) else -np.inf for i in range(len(o))]
    )


@pytest.mark.parametrize("category", LIBRARY)
def test_grasp_annotations(category, instances):
    for seed in SEEDS[:2]:
        inst = instances[(category, seed)]
        assert inst.grasps
        for g in inst.grasps:
            assert isinstance(g, GraspAnnotation)
            assert g.axis[2] == 0.0 and np.linalg.norm(g.axis) == pytest.approx(1.0)
            assert 0.008 <= g.width <= 0.070 and g.top_z >= 0.018 and g.height == JAW_HEIGHT
            lo, hi = inst.part(g.part).bounds
            assert np.all(g.center >= lo - 1e-9) and np.all(g.center <= hi + 1e-9)
            # Width: the material the closing jaws enclose along the axis, by ray casting.
            start = g.center - 0.5 * g.axis
            rlo, rhi = _ray_hits(inst, start[None], g.axis[None])
            runs = [[a - 0.5, b - 0.5] for a, b in _runs(rlo[0], rhi[0])]
            solid = [r for r in runs if r[0] <= 0 <= r[1]]
            if solid:
                span = solid[0]
            else:
                span = [max(r for r in runs if r[1] < 0)[0], min(r for r in runs if r[0] > 0)[1]]
            assert span[1] - span[0] == pytest.approx(g.width, abs=1e-4)
            assert (span[0] + span[1]) / 2 == pytest.approx(0.0, abs=1e-4)
            # Top of the part above the centre (above the contacts for hollow grasps).
            a, b = g.center + span[0] * g.axis, g.center + span[1] * g.axis
            probes = (
                [g.center[:2]]
                if solid
                else [a[:2] + 0.002 * g.axis[:2], b[:2] - 0.002 * g.axis[:2]]
            )
            assert _top(inst, probes, {g.part}).max() == pytest.approx(g.top_z, abs=1e-4)
            assert g.top_z >= g.center[2]
            # Room for the jaws beside the contacts and for the palm above the centre.
            perp = np.array([-g.axis[1], g.axis[0]])
            jaws = [
                g.center[:2]
                + s * g.axis[:2] * (g.width / 2 + JAW_OFFSET)
                + q * perp * PAD_HALF_WIDTH
                for s in (-1, 1)
                for q in (-1, 0, 1)
            ]
            assert _top(inst, jaws).max() <= g.center[2] - JAW_HEIGHT / 2 + 0.002
            assert _top(inst, [g.center[:2]]).max() <= g.center[2] + PALM_REACH


def test_validation_names_the_bad_value(instances):
    inst = instances[("mug", 0)]
    with pytest.raises(ConfigError, match="0.9"):
        ObjectInstance(inst.category, inst.parts, 0.9, inst.grasps, 0.1, 0.1)
    with pytest.raises(ConfigError, match="at least one grasp"):
        ObjectInstance(inst.category, inst.parts, inst.mass, (), 0.1, 0.1)
    g = inst.grasps[0]
    with pytest.raises(ConfigError, match="unit"):
        GraspAnnotation(g.part, g.center, np.array([1.0, 1.0, 0.0]), g.width, g.height, g.top_z)


# ----------------------------------------------------------------------------- MuJoCo


def _drop_scene(seed: int) -> tuple[mujoco.MjModel, list[str]]:
    spec = mujoco.MjSpec()
    spec.option.timestep = 0.002
    spec.worldbody.add_geom(
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[5, 5, 0.1],
        contype=1,
        conaffinity=3,
        friction=[1.0, 0.005, 0.0001],
    )
    rng = np.random.default_rng(seed)
    names = []
    for k, c in enumerate(LIBRARY):
        inst = sample_instance(c, rng)
        add_to_spec(
            spec,
            inst,
            f"{c}_{seed}",
            ((k % 8) * 0.35, (k // 8) * 0.35, 0.01),
            float(rng.uniform(-np.pi, np.pi)),
        )
        names.append(f"{c}_{seed}")
    return spec.compile(), names


@pytest.mark.parametrize("seed", [10, 11])
def test_objects_rest_stably_when_dropped(seed):
    model, names = _drop_scene(seed)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    start = data.qpos.copy()
    mujoco.mj_step(model, data, nstep=500)  # 1 s
    bad = []
    for name in names:
        a = model.jnt_qposadr[model.joint(f"{name}/freejoint").id]
        z0, z1 = np.zeros(9), np.zeros(9)
        mujoco.mju_quat2Mat(z0, start[a + 3 : a + 7])
        mujoco.mju_quat2Mat(z1, data.qpos[a + 3 : a + 7])
        tilt = np.degrees(np.arccos(np.clip(z0[[2, 5, 8]] @ z1[[2, 5, 8]], -1.0, 1.0)))
        shift = np.linalg.norm(data.qpos[a : a + 2] - start[a : a + 2])
        if shift > 0.02 or tilt > 10.0 or abs(data.qpos[a + 2]) > 0.005:
            bad.append((name, round(shift, 4), round(tilt, 1)))
    assert not bad


def test_add_to_spec_names_bits_and_mass():
    spec = mujoco.MjSpec()
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1, 1, 0.1])
    rng = np.random.default_rng(3)
    insts = [sample_instance(c, rng) for c in ("mug", "banana", "hammer", "teddy_bear")]
    for i, inst in enumerate(insts):
        add_to_spec(spec, inst, f"obj{i}", (0.3 * i, 0.0, 0.0), yaw=0.5 * i)
    with pytest.raises(ConfigError, match="obj0"):
        add_to_spec(spec, insts[0], "obj0", (0.0, 0.0, 0.0), 0.0)
    model = spec.compile()
    for i, inst in enumerate(insts):
        body = model.body(f"obj{i}")
        assert model.body_subtreemass[body.id] == pytest.approx(inst.mass, rel=1e-6)
        assert model.joint(f"obj{i}/freejoint").type[0] == mujoco.mjtJoint.mjJNT_FREE
        part = inst.parts[0]
        geom = model.geom(f"obj{i}/{part.name}/0")
        assert model.mesh(f"obj{i}/{part.name}/0").id >= 0
        assert (geom.contype[0], geom.conaffinity[0], geom.group[0], geom.condim[0]) == (1, 3, 1, 4)
        assert np.allclose(geom.friction, [part.friction, 0.01, 0.001])
        assert np.allclose(geom.rgba, part.rgba)
    assert model.ngeom == 1 + sum(len(inst.pieces) for inst in insts)
