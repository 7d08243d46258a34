"""Ground-truth grasp rectangles in head-camera pixels, from the objects' part annotations.

Each annotation (a grasp centre, a horizontal closing axis and the part's width, in the object
frame) is moved to the object's settled pose and projected at the part's top surface, where the
camera sees it; the opening is the part's width plus the jaws' clearance. A rectangle is kept
only when its centre pixel shows the object itself (occlusion-aware) and lies in the image, and
only for objects still upright (the annotations assume the rest pose).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from s2g_bench.grasp import rectangle
from s2g_bench.sim.camera import PinholeCamera
from s2g_bench.sim.humanoid import GRIPPER_MAX_OPENING
from s2g_bench.sim.world import TabletopWorld

JAW_CLEARANCE = 0.012  # metres of opening beyond the part width, both jaws together
_UPRIGHT_COS = np.cos(np.deg2rad(20.0))


@dataclass(frozen=True)
class GroundTruth:
    """Visible ground-truth grasps of one object.

    Attributes:
        rects: (K, 5) float32 ``[cx, cy, angle, width, height]`` rectangles, pixels.
        parts: K part names, one per rectangle.
        pixels: Number of the object's pixels in the head camera's view.
    """

    rects: np.ndarray
    parts: tuple[str, ...]
    pixels: int


def opening(part_width: float) -> float:
    """Jaw opening for a part of this width, metres: the width plus clearance, capped."""
    return min(part_width + JAW_CLEARANCE, GRIPPER_MAX_OPENING)


def object_grasps(
    world: TabletopWorld, camera: PinholeCamera, mask: np.ndarray, index: int
) -> GroundTruth:
    """Visible grasp rectangles of the layout's ``index``-th object.

    Args:
        world: The world, after ``load`` (objects settled).
        camera: The head camera.
        mask: (H, W) object-index mask from :meth:`TabletopWorld.object_mask`.
        index: Index of the object in the layout.
    """
    assert world.layout is not None  # the world is loaded (see Args)
    obj = world.layout.objects[index]
    pixels = int(np.count_nonzero(mask == index))
    rot = world.object_rotation(obj.name)
    pos = world.object_position(obj.name)
    grasps = obj.instance.grasps
    if rot[2, 2] < _UPRIGHT_COS or not grasps:
        return GroundTruth(np.zeros((0, 5), np.float32), (), pixels)
    tops, jaw_a, jaw_b, side = [], [], [], []
    for g in grasps:
        top = np.array([g.center[0], g.center[1], g.top_z])
        half = 0.5 * opening(g.width) * np.asarray(g.axis)
        across = np.cross([0.0, 0.0, 1.0], g.axis) * 0.5 * g.height
        tops.append(top)
        jaw_a.append(top - half)
        jaw_b.append(top + half)
        side.append(top + across)
    world_pts = np.concatenate([tops, jaw_a, jaw_b, side]) @ rot.T + pos
    px, _ = camera.project(world_pts)
    k = len(grasps)
    centre, pa, pb, ps = px[:k], px[k : 2 * k], px[2 * k : 3 * k], px[3 * k :]
    height_px = 2 * np.linalg.norm(ps - centre, axis=1)
    rects = rectangle.from_jaw_points(pa, pb, height_px)
    rects[:, :2] = centre
    keep = []
    for i in range(k):
        u, v = np.rint(centre[i]).astype(int)
        inside = 0 <= u < camera.width and 0 <= v < camera.height
        if inside and mask[v, u] == index and opening(grasps[i].width) < GRIPPER_MAX_OPENING:
            keep.append(i)
    parts = tuple(grasps[i].part for i in keep)
    return GroundTruth(rects[keep].astype(np.float32), parts, pixels)


def all_grasps(world: TabletopWorld, camera: PinholeCamera, mask: np.ndarray) -> list[GroundTruth]:
    """:func:`object_grasps` for every object of the layout, in layout order."""
    assert world.layout is not None  # the world is loaded
    return [object_grasps(world, camera, mask, i) for i in range(len(world.layout.objects))]
