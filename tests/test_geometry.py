"""Camera projection, grasp rectangles and camera noise against independent computations."""

import numpy as np
import pytest

from s2g_bench.errors import ConfigError
from s2g_bench.grasp import rectangle
from s2g_bench.sim.camera import PinholeCamera, intrinsics_from_fovy
from s2g_bench.sim.camera_noise import CameraNoise, resolve_camera_noise


def _camera() -> PinholeCamera:
    # Looking straight down from 1 m: optical +z is world -z, image u along world +x.
    rot = np.column_stack([[1, 0, 0], [0, -1, 0], [0, 0, -1]]).astype(float)
    return PinholeCamera(intrinsics_from_fovy(60.0, 64, 48), np.array([0, 0, 1.0]), rot, 64, 48)


def test_intrinsics_match_field_of_view():
    k = intrinsics_from_fovy(60.0, 64, 48)
    # The top image edge (v = -0.5) is at half the vertical field of view.
    assert np.degrees(np.arctan((k[1, 2] + 0.5) / k[1, 1])) == pytest.approx(30.0)
    assert k[0, 0] == k[1, 1]


def test_project_deproject_round_trip():
    cam = _camera()
    rng = np.random.default_rng(0)
    pts = rng.uniform([-0.2, -0.2, 0.0], [0.2, 0.2, 0.5], (50, 3))
    px, depth = cam.project(pts)
    assert np.allclose(depth, 1.0 - pts[:, 2])
    assert np.allclose(cam.deproject(px, depth), pts, atol=1e-9)
    on_plane = cam.intersect_plane_z(px, 0.3)
    assert np.allclose(on_plane[:, 2], 0.3)
    assert np.allclose(cam.project(on_plane)[0], px, atol=1e-9)


def test_rectangle_corners_by_hand():
    # Angle 0: jaws open along +u; width 10 along u, height 4 along v.
    c = rectangle.corners(np.array([20, 10, 0.0, 10, 4]))
    assert np.allclose(np.sort(c[:, 0]), [15, 15, 25, 25])
    assert np.allclose(np.sort(c[:, 1]), [8, 8, 12, 12])
    # 90 degrees counter-clockwise on screen: the opening points up (-v).
    c = rectangle.corners(np.array([20, 10, np.pi / 2, 10, 4]))
    assert np.allclose(np.sort(c[:, 1]), [5, 5, 15, 15])
    assert np.allclose(np.sort(c[:, 0]), [18, 18, 22, 22])


def test_rectangle_from_jaw_points_inverts_corners():
    rng = np.random.default_rng(1)
    for _ in range(20):
        rect = np.array([*rng.uniform(0, 100, 2), rng.uniform(-1.5, 1.5), *rng.uniform(5, 30, 2)])
        d = rectangle.opening_direction(rect[2]) * rect[3] / 2
        back = rectangle.from_jaw_points(rect[:2] - d, rect[:2] + d, np.array([rect[4]]))[0]
        assert np.allclose(back[[0, 1, 3, 4]], rect[[0, 1, 3, 4]], atol=1e-4)
        assert np.isclose(rectangle.wrap_angle(back[2] - rect[2]), 0, atol=1e-5)


def test_camera_noise_statistics():
    noise = CameraNoise(lam=10.0, sigma=0.02)
    img = np.full((200, 200, 3), 128, np.uint8)
    out = noise.apply(img, np.random.default_rng(0)).astype(float) / 255
    x = 128 / 255
    # Poisson(lam x)/lam has mean x, variance x/lam; Gaussian adds sigma^2.
    assert out.mean() == pytest.approx(x, abs=0.01)
    assert out.var() == pytest.approx(x / 10 + 0.02**2, rel=0.1)
    same = noise.apply(img, np.random.default_rng(0))
    assert np.array_equal(same, noise.apply(img, np.random.default_rng(0)))


def test_camera_noise_presets_and_errors():
    assert resolve_camera_noise("mild") == CameraNoise(30.0, 0.01)
    assert resolve_camera_noise("severe") == CameraNoise(10.0, 0.02)
    assert resolve_camera_noise({"lam": 5, "sigma": 0.1}) == CameraNoise(5.0, 0.1)
    assert resolve_camera_noise("none") is None
    with pytest.raises(ConfigError, match="unknown camera noise preset"):
        resolve_camera_noise("loud")
    with pytest.raises(ConfigError, match="lam"):
        CameraNoise(lam=0.0, sigma=0.1)
