"""From a grasp rectangle in pixels to a top-down parallel-jaw grasp pose in the world.

The pixels between the jaws (the middle of the rectangle) are lifted with the depth image; the
highest of them is the top of what the jaws will close on. The centre and jaw pixels are cast
onto the horizontal plane at that height, which gives the grasp point, the closing axis and the
opening in metres. Using the top between the jaws rather than the depth at the centre pixel
matters for hollow objects: across a cup's rim the centre pixel looks into the cup. The fingers
close a little below that top, never lower than the table allows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from s2g_bench.errors import InvalidActionError
from s2g_bench.grasp import rectangle
from s2g_bench.sim.camera import PinholeCamera

DEPTH_BELOW_SURFACE = 0.02  # metres the grasp centre sits below the seen top surface
TOP_SAMPLES = (9, 3)  # pixels sampled along the opening and across it, inside the jaws
TOP_SPAN = (0.7, 0.5)  # fraction of the rectangle's width and height they cover
MIN_ABOVE_TABLE = 0.022  # metres of the grasp centre above the table: pads clear the table
OPENING_MARGIN = 0.01  # metres the jaws open beyond the rectangle's width
MIN_OPENING = 0.03  # metres


@dataclass(frozen=True)
class GraspPose:
    """A top-down grasp.

    Attributes:
        position: (3,) where the grasp site closes, metres, world frame.
        axis: (3,) unit horizontal closing direction, world frame.
        opening: Jaw opening before closing, metres.
        surface: (3,) the centre's ray at the height of the top between the jaws, metres.
    """

    position: np.ndarray
    axis: np.ndarray
    opening: float
    surface: np.ndarray

    def rotation(self, flip: bool = False) -> np.ndarray:
        """(3, 3) grasp-site orientation: +z down (approach), +y along the closing axis."""
        y = -self.axis if flip else self.axis
        z = np.array([0.0, 0.0, -1.0])
        x = np.cross(y, z)
        return np.column_stack([x, y, z])


def validate_action(action: np.ndarray) -> np.ndarray:
    """Checks an action's shape and finiteness; returns it as a (5,) float64 array."""
    arr = np.asarray(action, dtype=np.float64)
    if arr.shape != (5,):
        raise InvalidActionError(
            f"action must have shape (5,) [cx, cy, angle, width, height], got {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise InvalidActionError(f"action holds NaN or inf: {arr.tolist()}")
    return arr


def in_image(action: np.ndarray, width: int, height: int) -> bool:
    """Whether a rectangle's centre lies inside the image."""
    return 0 <= action[0] <= width - 1 and 0 <= action[1] <= height - 1


def grasp_from_rectangle(
    action: np.ndarray,
    depth: np.ndarray,
    camera: PinholeCamera,
    table_height: float,
    max_opening: float,
) -> GraspPose | None:
    """Turns a rectangle into a grasp pose, or None where the image shows no surface there.

    Args:
        action: (5,) ``[cx, cy, angle, width, height]``, centre inside the image.
        depth: (H, W) float32 metres.
        camera: The camera the rectangle is drawn in.
        table_height: z of the table top, metres.
        max_opening: The gripper's widest opening, metres.
    """
    h, w = depth.shape
    along = rectangle.opening_direction(action[2])
    across = np.array([-along[1], along[0]])
    a_off = np.linspace(-0.5, 0.5, TOP_SAMPLES[0]) * TOP_SPAN[0] * max(float(action[3]), 1.0)
    c_off = np.linspace(-0.5, 0.5, TOP_SAMPLES[1]) * TOP_SPAN[1] * max(float(action[4]), 1.0)
    grid = action[:2] + a_off[:, None, None] * along + c_off[None, :, None] * across
    px = np.rint(grid.reshape(-1, 2)).astype(int)
    px = px[(px[:, 0] >= 0) & (px[:, 0] < w) & (px[:, 1] >= 0) & (px[:, 1] < h)]
    z_cam = depth[px[:, 1], px[:, 0]].astype(np.float64)
    valid = np.isfinite(z_cam) & (z_cam > 0) & (z_cam < 5.0)
    if not valid.any():
        return None
    seen = camera.deproject(px[valid].astype(np.float64), z_cam[valid])  # (N, 3) world
    top = float(seen[:, 2].max())
    half = 0.5 * max(float(action[3]), 1.0) * along
    centre, a, b = camera.intersect_plane_z(
        np.array([action[:2], action[:2] - half, action[:2] + half]), top
    )
    surface = centre
    axis = b - a
    axis[2] = 0.0
    span = float(np.linalg.norm(axis))
    axis = axis / span if span > 1e-9 else np.array([1.0, 0.0, 0.0])
    opening = float(np.clip(span + OPENING_MARGIN, MIN_OPENING, max_opening))
    z = max(table_height + MIN_ABOVE_TABLE, surface[2] - DEPTH_BELOW_SURFACE)
    position = np.array([surface[0], surface[1], z])
    return GraspPose(position=position, axis=axis, opening=opening, surface=surface)
