"""Triangle meshes of a MuJoCo model's visible bodies, for logging to Rerun.

Each body's visual geoms (primitives tessellated with trimesh, meshes read from the model) are
merged into one mesh in the body frame, so that one transform per body animates it.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import trimesh

_MAX_VISIBLE_GROUP = 2  # geom groups 0-2 are drawn; 3+ hold collision-only geoms


@dataclass(frozen=True)
class BodyMesh:
    """A body's visual geometry: vertices (V, 3) metres in the body frame, faces (F, 3),
    per-vertex colours (V, 4) uint8."""

    body_id: int
    name: str
    vertices: np.ndarray
    faces: np.ndarray
    colors: np.ndarray


def _geom_mesh(model: mujoco.MjModel, g: int) -> trimesh.Trimesh | None:
    gtype, size = model.geom_type[g], model.geom_size[g]
    t = mujoco.mjtGeom
    if gtype == t.mjGEOM_BOX:
        return trimesh.creation.box(extents=2 * size)
    if gtype == t.mjGEOM_SPHERE:
        return trimesh.creation.icosphere(subdivisions=2, radius=size[0])
    if gtype == t.mjGEOM_CAPSULE:
        return trimesh.creation.capsule(height=2 * size[1], radius=size[0], count=[12, 12])
    if gtype == t.mjGEOM_CYLINDER:
        return trimesh.creation.cylinder(radius=size[0], height=2 * size[1], sections=16)
    if gtype == t.mjGEOM_ELLIPSOID:
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
        mesh.apply_scale(size)
        return mesh
    if gtype == t.mjGEOM_MESH:
        m = model.geom_dataid[g]
        v0, nv = model.mesh_vertadr[m], model.mesh_vertnum[m]
        f0, nf = model.mesh_faceadr[m], model.mesh_facenum[m]
        return trimesh.Trimesh(
            model.mesh_vert[v0 : v0 + nv], model.mesh_face[f0 : f0 + nf], process=False
        )
    return None  # planes and height fields are not drawn


def _posed_geom(model: mujoco.MjModel, g: int) -> tuple[trimesh.Trimesh, np.ndarray] | None:
    """A visible geom's mesh in its body's frame and its (4,) uint8 colour, or None."""
    if model.geom_group[g] > _MAX_VISIBLE_GROUP or model.geom_rgba[g, 3] == 0:
        return None
    mesh = _geom_mesh(model, g)
    if mesh is None:
        return None
    pose = np.eye(4)
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, model.geom_quat[g])
    pose[:3, :3], pose[:3, 3] = mat.reshape(3, 3), model.geom_pos[g]
    mesh.apply_transform(pose)
    return mesh, (np.clip(model.geom_rgba[g], 0, 1) * 255).astype(np.uint8)


def body_meshes(model: mujoco.MjModel) -> list[BodyMesh]:
    """Merged visual meshes of every body with visible geoms; body 0 (the world) included."""
    per_body: dict[int, list[tuple[trimesh.Trimesh, np.ndarray]]] = {}
    for g in range(model.ngeom):
        posed = _posed_geom(model, g)
        if posed is not None:
            per_body.setdefault(int(model.geom_bodyid[g]), []).append(posed)
    out = []
    for body, items in per_body.items():
        offsets = np.cumsum([0] + [len(m.vertices) for m, _ in items[:-1]])
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body) or f"body{body}"
        out.append(
            BodyMesh(
                body_id=body,
                name=name,
                vertices=np.concatenate([m.vertices for m, _ in items]).astype(np.float32),
                faces=np.concatenate(
                    [m.faces + o for (m, _), o in zip(items, offsets, strict=True)]
                ).astype(np.uint32),
                colors=np.concatenate([np.tile(c, (len(m.vertices), 1)) for m, c in items]),
            )
        )
    return out
