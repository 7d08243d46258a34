"""Pinhole geometry of MuJoCo cameras: intrinsics, extrinsics, projection and deprojection.

Pixel coordinates follow OpenCV: ``u`` to the right, ``v`` down, the centre of pixel (0, 0) at
(0, 0). MuJoCo cameras look along their -z axis with +y up; the optical frame used here is
OpenCV's (+z forward, +y down), so ``R_optical = R_mujoco @ diag(1, -1, -1)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from s2g_bench.errors import ConfigError

_MJ_TO_CV = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class PinholeCamera:
    """A posed pinhole camera.

    Attributes:
        intrinsics: (3, 3) camera matrix K, pixels.
        position: (3,) optical centre, metres, world frame.
        rotation: (3, 3) optical-frame axes as columns in the world frame (+z forward).
        width: Image width, pixels.
        height: Image height, pixels.
    """

    intrinsics: np.ndarray
    position: np.ndarray
    rotation: np.ndarray
    width: int
    height: int

    @classmethod
    def from_mujoco(
        cls, model: mujoco.MjModel, data: mujoco.MjData, camera: str, width: int, height: int
    ) -> PinholeCamera:
        """Reads a camera's pose from ``data`` (after ``mj_forward``) and its fovy from ``model``."""
        cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if cam_id < 0:
            raise ConfigError(f"camera {camera!r} is not in the model")
        return cls(
            intrinsics=intrinsics_from_fovy(float(model.cam_fovy[cam_id]), width, height),
            position=data.cam_xpos[cam_id].copy(),
            rotation=data.cam_xmat[cam_id].reshape(3, 3) @ _MJ_TO_CV,
            width=width,
            height=height,
        )

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Projects world points to pixels.

        Args:
            points: (N, 3) world coordinates, metres.

        Returns:
            pixels: (N, 2) float ``(u, v)``. depth: (N,) metres along the optical axis.
        """
        cam = (np.asarray(points, np.float64) - self.position) @ self.rotation  # (N, 3)
        z = cam[:, 2]
        uvw = cam @ self.intrinsics.T
        with np.errstate(divide="ignore", invalid="ignore"):
            pixels = uvw[:, :2] / z[:, None]
        return pixels, z

    def deproject(self, pixels: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """Lifts pixels with their depth to world points.

        Args:
            pixels: (N, 2) float ``(u, v)``.
            depth: (N,) metres along the optical axis.

        Returns:
            (N, 3) world coordinates, metres.
        """
        pixels = np.atleast_2d(np.asarray(pixels, np.float64))
        depth = np.asarray(depth, np.float64).reshape(-1)
        k = self.intrinsics
        x = (pixels[:, 0] - k[0, 2]) / k[0, 0] * depth
        y = (pixels[:, 1] - k[1, 2]) / k[1, 1] * depth
        cam = np.stack([x, y, depth], axis=1)
        return cam @ self.rotation.T + self.position

    def ray(self, pixels: np.ndarray) -> np.ndarray:
        """Unit viewing rays in the world frame for (N, 2) pixels: (N, 3)."""
        far = self.deproject(pixels, np.ones(len(np.atleast_2d(pixels))))
        rays = far - self.position
        return rays / np.linalg.norm(rays, axis=1, keepdims=True)

    def intersect_plane_z(self, pixels: np.ndarray, z: float) -> np.ndarray:
        """Points where the rays through (N, 2) pixels cross the plane ``z``: (N, 3) metres."""
        rays = self.ray(pixels)
        t = (z - self.position[2]) / rays[:, 2]
        return self.position + t[:, None] * rays


def intrinsics_from_fovy(fovy_deg: float, width: int, height: int) -> np.ndarray:
    """MuJoCo's camera matrix for a vertical field of view: (3, 3) float32, pixels.

    MuJoCo uses square pixels, so ``fx == fy`` and the horizontal field follows the aspect.
    """
    f = 0.5 * height / np.tan(np.deg2rad(fovy_deg) / 2)
    return np.array(
        [[f, 0.0, (width - 1) / 2], [0.0, f, (height - 1) / 2], [0.0, 0.0, 1.0]], np.float32
    )
