"""Adds an :class:`ObjectInstance` to a ``mujoco.MjSpec`` as a free body of convex mesh geoms."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from s2g_bench.errors import ConfigError
from s2g_bench.sim.objects.instance import ObjectInstance

# Collision bits: objects collide with the table (contype 1 / conaffinity 3), with each other
# and with the robot (contype 2 / conaffinity 1).
OBJECT_CONTYPE = 1
OBJECT_CONAFFINITY = 3
OBJECT_GROUP = 1  # geom group: visible and colliding
TORSIONAL_FRICTION = 0.01
ROLLING_FRICTION = 0.001


def yaw_quat(yaw: float) -> np.ndarray:
    """Quaternion (w, x, y, z) of a rotation by ``yaw`` radians about z."""
    return np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])


def add_to_spec(
    spec: mujoco.MjSpec,
    instance: ObjectInstance,
    name: str,
    pos: Sequence[float] | np.ndarray,
    yaw: float,
) -> mujoco.MjsBody:
    """Adds ``instance`` as body ``name`` with a free joint ``f"{name}/freejoint"``.

    One mesh asset and one geom per convex piece, both named ``f"{name}/{part}/{i}"``, with the
    part's colour and friction ``[mu, 0.01, 0.001]`` and the piece's share of the mass (so
    MuJoCo scales each convex mesh's inertia to it rather than assuming a density). ``pos`` is
    the world position of the object frame's origin (the bottom centre, so a z of the table top
    rests it on the table); ``yaw`` rotates it about z.
    """
    pos = np.asarray(pos, dtype=np.float64)
    if pos.shape != (3,) or not np.all(np.isfinite(pos)) or not np.isfinite(yaw):
        raise ConfigError(f"object pos must be 3 finite numbers and yaw finite, got {pos}, {yaw}")
    if spec.body(name) is not None:
        raise ConfigError(f"spec already has a body named {name!r}")
    body = spec.worldbody.add_body(name=name, pos=pos, quat=yaw_quat(float(yaw)))
    body.add_freejoint(name=f"{name}/freejoint")
    for part in instance.parts:
        masses = part.piece_masses
        friction = [part.friction, TORSIONAL_FRICTION, ROLLING_FRICTION]
        for i, piece in enumerate(part.pieces):
            label = f"{name}/{part.name}/{i}"
            mesh = spec.add_mesh(name=label)
            mesh.uservert = piece.vertices.ravel().tolist()
            mesh.userface = piece.faces.ravel().tolist()
            mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_CONVEX
            body.add_geom(
                name=label,
                type=mujoco.mjtGeom.mjGEOM_MESH,
                meshname=label,
                rgba=part.rgba,
                friction=friction,
                mass=float(masses[i]),
                contype=OBJECT_CONTYPE,
                conaffinity=OBJECT_CONAFFINITY,
                condim=4,
                group=OBJECT_GROUP,
            )
    return body
