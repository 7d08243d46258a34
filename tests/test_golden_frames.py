"""First head-camera frames match golden images (regenerate with tests/regenerate_golden.py)."""

import cv2
import numpy as np
import pytest

from tests.regenerate_golden import CASES, GOLDEN, frame


@pytest.mark.parametrize("env_id", sorted(CASES))
def test_first_frame_matches_golden(env_id):
    seed = CASES[env_id]
    golden = cv2.imread(str(GOLDEN / f"{env_id}_seed{seed}_64.png"))[:, :, ::-1]
    rgb = frame(env_id, seed)
    diff = np.abs(rgb.astype(int) - golden.astype(int))
    # Tolerance for rasteriser differences between Mesa builds, not for a changed scene.
    assert diff.mean() < 2.0 and (diff > 40).mean() < 0.01
