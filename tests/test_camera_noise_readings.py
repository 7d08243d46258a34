"""The two readings of the paper's camera noise: intensities in [0, 1] and photons per grey level.

Checked against independent computations: the noise's standard deviation at mid-grey against
``sqrt(x / lam + sigma^2)`` (and, for the 0-255 presets, a draw of ``Poisson(lam * X) / lam`` on
grey levels ``X`` written out here), and the presets reach the suites and the envs by name.
"""

import gymnasium as gym
import numpy as np
import pytest

import s2g_bench  # noqa: F401  (registers the envs)
from s2g_bench.bench.suites import CAMERA_LEVELS, Condition
from s2g_bench.sim.camera_noise import NOISE_PRESETS, CameraNoise, resolve_camera_noise

MID = 128  # grey level, x = 128 / 255
PAPER = {"mild": (30.0, 0.01), "severe": (10.0, 0.02)}  # the paper's lambda, sigma


@pytest.mark.parametrize("level", ["mild", "severe"])
def test_both_readings_of_each_paper_level(level):
    lam, sigma = PAPER[level]
    assert resolve_camera_noise(level) == CameraNoise(lam, sigma)  # today's, unchanged
    assert resolve_camera_noise(f"{level}-255") == CameraNoise(lam * 255, sigma)


@pytest.mark.parametrize("name", ["mild", "severe", "mild-255", "severe-255"])
def test_standard_deviation_at_mid_grey(name):
    noise = NOISE_PRESETS[name]
    assert noise is not None
    x = MID / 255
    img = np.full((200, 200, 3), MID, np.uint8)
    out = noise.apply(img, np.random.default_rng(1)).astype(np.float64) / 255
    expected = np.sqrt(x / noise.lam + noise.sigma**2)
    assert noise.std(x) == pytest.approx(expected)
    quantised = np.sqrt(expected**2 + (1 / 255) ** 2 / 12)  # rounding to grey levels adds 1/12
    heavy = not name.endswith("255")  # clipping to [0, 1] trims the heavy presets' tails a little
    assert out.std() == pytest.approx(quantised, rel=0.05 if heavy else 0.02)
    assert out.mean() == pytest.approx(x, abs=0.01 if name.endswith("255") else 0.02)


@pytest.mark.parametrize("level", ["mild", "severe"])
def test_the_255_reading_is_photons_per_grey_level(level):
    """``Poisson(lam * X) / lam + N(0, (255 sigma)^2)`` on grey levels X, written out."""
    lam, sigma = PAPER[level]
    grey = np.full(200_000, float(MID))
    rng = np.random.default_rng(2)
    direct = rng.poisson(lam * grey) / lam + rng.normal(0.0, 255 * sigma, grey.shape)
    preset = NOISE_PRESETS[f"{level}-255"]
    assert preset is not None
    assert direct.std() / 255 == pytest.approx(preset.std(MID / 255), rel=0.01)
    assert preset.std(0.5) == pytest.approx(
        {"mild": 0.0129, "severe": 0.0244}[level], abs=5e-4
    )  # the figures in camera_noise.py's docstring
    assert NOISE_PRESETS[level].std(0.5) == pytest.approx(
        {"mild": 0.129, "severe": 0.224}[level], abs=1e-3
    )


def test_presets_reach_the_suites_and_the_envs():
    from s2g_bench.bench.suites import load_suite

    assert set(CAMERA_LEVELS) == set(NOISE_PRESETS)
    assert [c.camera for c in load_suite("paper").conditions] == list(NOISE_PRESETS)
    assert Condition("joe", "clean", "mild-255").name == "joe/clean/mild-255"
    clean = gym.make("S2G-SingleObject-v0", resolution=64, speech=False)
    noisy = gym.make("S2G-SingleObject-v0", resolution=64, speech=False, camera_noise="mild-255")
    heavy = gym.make("S2G-SingleObject-v0", resolution=64, speech=False, camera_noise="mild")
    oc, on, oh = (e.reset(seed=5)[0]["rgb"].astype(int) for e in (clean, noisy, heavy))
    assert 1.0 < np.abs(on - oc).mean() < 5.0 < np.abs(oh - oc).mean()
    for env in (clean, noisy, heavy):
        env.close()
