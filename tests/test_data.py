"""Dataset generation (determinism, resume), the maps round trip and the loader's shapes."""

import json

import numpy as np
import pytest

from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.data.generate import DataConfig, generate, sized_config
from s2g_bench.errors import ConfigError
from s2g_bench.grasp.maps import maps_to_rects, rects_to_maps
from s2g_bench.grasp.metrics import grasp_success
from s2g_bench.io import write_npz

TINY = DataConfig(samples={"train": 6, "val": 2, "test": 4}, samples_per_shard=3)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("data") / "a"
    generate(root, TINY, progress=False)
    return root


def test_maps_round_trip():
    for rect in (
        [60.0, 40.0, 0.5, 24.0, 12.0],
        [30.0, 70.0, -1.3, 16.0, 8.0],
        [90, 20, 1.5, 30, 15],
    ):
        maps = rects_to_maps(np.array([rect]), (80, 112), 0.5)
        back = maps_to_rects(maps, 0.5, height_ratio=0.5)[0]
        assert np.hypot(*(back[:2] - rect[:2])) < 2.0
        assert grasp_success(back, np.array([rect]))
        assert maps[0].max() == 1.0 and np.all(np.abs(maps[1:3]) <= 1) and maps[3].max() <= 1


def test_decoding_within_a_mask_picks_the_best_peak_there():
    strong, weak = [60.0, 40.0, 0.5, 24.0, 12.0], [170.0, 110.0, -1.0, 16.0, 8.0]
    maps = rects_to_maps(np.array([strong, weak]), (80, 112), 0.5)
    maps[0] *= np.where(np.arange(112) < 56, 1.0, 0.6)  # the left grasp is the stronger one
    assert grasp_success(maps_to_rects(maps, 0.5)[0], np.array([strong]))
    right = np.zeros((80, 112), bool)
    right[:, 70:] = True
    inside = maps_to_rects(maps, 0.5, within=right)[0]
    assert grasp_success(inside, np.array([weak])) and not grasp_success(inside, np.array([strong]))
    with pytest.raises(ConfigError, match="non-empty"):
        maps_to_rects(maps, 0.5, within=np.zeros((80, 112), bool))


def test_smoothing_sigmas_default_to_gr_convnets_and_zero_keeps_a_map_raw():
    """Two equal quality plateaus 4 pixels apart: smoothed with sigma 2, the peak sits between
    them, on neither; unsmoothed, on the first pixel of the maximum."""
    from s2g_bench.grasp.maps import SMOOTHING, smooth_maps

    rng = np.random.default_rng(0)
    maps = rng.normal(size=(4, 80, 112))
    assert SMOOTHING == (2.0, 2.0, 1.0)
    np.testing.assert_array_equal(smooth_maps(maps), smooth_maps(maps, (2.0, 2.0, 1.0)))
    raw = smooth_maps(maps, (0.0, 0.0, 0.0))
    np.testing.assert_array_equal(raw[0], maps[0])
    np.testing.assert_allclose(raw[1], 0.5 * np.arctan2(maps[2], maps[1]))
    np.testing.assert_allclose(raw[2], maps[3] * 40)
    plateaus = np.zeros((4, 80, 112))
    plateaus[0, 40, 50:52] = plateaus[0, 40, 54:56] = 1.0
    plateaus[1] = 1.0  # angle 0 everywhere
    peak = maps_to_rects(plateaus, 1.0, sigmas=(2.0, 2.0, 1.0))[0]
    assert 52.0 < peak[0] < 54.0  # pixel 52 or 53 (+ 0.5), between the plateaus
    assert maps_to_rects(plateaus, 1.0, sigmas=(0.0, 2.0, 1.0))[0][0] == 50.5


def test_mirror_flips_images_and_grasps_inside_the_crop():
    import torch

    from s2g_bench.data.augment import mirror_batch, mirror_masks

    crop = (40, 16, 160, 192)  # (top, left, height, width): mirrored about x = 16 + 96
    rects = [np.array([[70.0, 90.0, 0.5, 24.0, 12.0]]), np.array([[150.0, 120.0, -1.2, 20, 10]])]

    def maps_of(r):
        r = r.copy()
        r[:, :2] -= (crop[1], crop[0])
        return rects_to_maps(r, (80, 96), 0.5)

    images = torch.randint(0, 256, (2, 3, 224, 224), dtype=torch.uint8)
    maps = torch.from_numpy(np.stack([maps_of(r) for r in rects]))
    flipped_images, flipped_maps = mirror_batch(
        images, maps, torch.tensor([0, 1]), np.array([True, False]), crop
    )
    inside = slice(crop[1], crop[1] + crop[3])
    assert torch.equal(flipped_images[0, ..., inside], images[0, ..., inside].flip(-1))
    assert torch.equal(flipped_images[0, ..., : crop[1]], images[0, ..., : crop[1]])
    assert torch.equal(flipped_images[1], images[1]) and torch.equal(flipped_maps[1], maps[1])

    def assert_decodes_to_mirror(mirrored_maps, axis):
        """The maps decode to rects[0] mirrored about the crop's centre along ``axis`` (0: x,
        1: y), its angle negated, and not to rects[0] itself."""
        back = maps_to_rects(mirrored_maps.numpy(), 0.5, height_ratio=0.5)[0]
        back[:2] += (crop[1], crop[0])
        mirrored = rects[0].copy()
        centre = crop[1] + crop[3] / 2 if axis == 0 else crop[0] + crop[2] / 2
        mirrored[:, axis] = 2 * centre - mirrored[:, axis]
        mirrored[:, 2] *= -1
        assert np.hypot(*(back[:2] - mirrored[0, :2])) < 2.0 and grasp_success(back, mirrored)
        assert not grasp_success(back, rects[0])  # not where it was

    # Left to right: x -> 2 * 112 - x, angle -> -angle.
    assert_decodes_to_mirror(flipped_maps[0], axis=0)
    twice = mirror_batch(flipped_images, flipped_maps, torch.tensor([0, 1]), [True, False], crop)
    assert torch.equal(twice[0], images) and torch.equal(twice[1], maps)
    # Target masks follow their scene: the two samples of scene 0 mirror, scene 1's does not.
    masks = torch.rand(3, 80, 96) > 0.5
    flipped = mirror_masks(masks, torch.tensor([0, 1, 0]), np.array([True, False]))
    assert torch.equal(flipped[0], masks[0].flip(-1)) and torch.equal(flipped[2], masks[2].flip(-1))
    assert torch.equal(flipped[1], masks[1])


def test_npz_writing_is_deterministic(tmp_path):
    arrays = {"a": np.arange(10), "b": np.ones((3, 4), np.float32)}
    write_npz(tmp_path / "x.npz", arrays)
    write_npz(tmp_path / "y.npz", arrays)
    assert (tmp_path / "x.npz").read_bytes() == (tmp_path / "y.npz").read_bytes()
    with np.load(tmp_path / "x.npz") as z:
        np.testing.assert_array_equal(z["a"], arrays["a"])


def test_same_seed_same_bytes_and_resume(tiny, tmp_path):
    manifest = json.loads((tiny / "manifest.json").read_text())
    assert [r["samples"] for r in manifest["shards"]] == [3, 3, 2, 3, 1]
    assert manifest["counts"]["train"]["unseen"] == manifest["counts"]["val"]["unseen"] == 0
    # An interrupted run: only the first shard and the config exist, plus a torn temp file.
    other = tmp_path / "b"
    other.mkdir()
    for name in ("config.json", "train-0000.npz"):
        (other / name).write_bytes((tiny / name).read_bytes())
    (other / "train-0001.npz").write_bytes((tiny / "train-0001.npz").read_bytes()[:100])
    generate(other, TINY, progress=False)
    for row in manifest["shards"]:
        assert (other / row["file"]).read_bytes() == (tiny / row["file"]).read_bytes()
    assert (other / "manifest.json").read_bytes() == (tiny / "manifest.json").read_bytes()


def test_larger_train_split_keeps_the_smaller_datasets_shards(tiny, tmp_path):
    cfg = sized_config(15000, train=24000)
    assert cfg.samples == {"train": 24000, "val": 1000, "test": 2000}
    assert sized_config(15000).samples == {"train": 12000, "val": 1000, "test": 2000}
    bigger = DataConfig(samples={"train": 9, "val": 2, "test": 4}, samples_per_shard=3)
    generate(tmp_path / "big", bigger, progress=False)
    for row in json.loads((tiny / "manifest.json").read_text())["shards"]:
        assert (tmp_path / "big" / row["file"]).read_bytes() == (tiny / row["file"]).read_bytes()
    assert (tmp_path / "big" / "train-0002.npz").exists()


def test_other_config_is_refused(tiny):
    with pytest.raises(ConfigError):
        generate(tiny, DataConfig(samples={"train": 6, "val": 2, "test": 4}, samples_per_shard=2))


def test_dataset_and_loader_shapes(tiny):
    import torch

    ds = GraspDataset(tiny, "train")
    assert len(ds) == 6
    item = ds[0]
    assert item["image"].shape == (3, 224, 224) and item["maps"].shape == (4, 80, 112)
    assert ds.target_rects(0).shape[1] == 5 and len(ds.train_rects(0)) >= 1
    s = ds.samples[0]
    assert s["speech"] == {
        "text": s["instruction"],
        "voice": "joe",
        "seed": s["speech"]["seed"],
        "condition": "clean",
    }
    # The target mask: the target's pixels of the crop (40, 0, 160, 224) at half resolution,
    # under the centre of its grasps.
    mask = ds.target_mask(0)
    expected = ds.masks[s["scene"], 40:200:2, 0:224:2] == s["object"]
    assert mask.shape == (80, 112) and mask.any() and np.array_equal(mask, expected)
    batch = next(iter(make_loader(ds, batch_size=4, seed=0)))
    n = len(batch["instructions"])
    assert batch["maps"].shape == (n, 4, 80, 112)
    assert batch["target_masks"].shape == (n, 80, 112) and batch["target_masks"].dtype == torch.bool
    assert int(batch["image_index"].max()) < batch["images"].shape[0]
    test = GraspDataset(tiny, "test")
    assert {x["category_split"] for x in test.samples} <= {"seen", "unseen"}


def test_completed_labels_extend_every_objects_rectangles_and_maps(tiny):
    plain = GraspDataset(tiny, "train")
    done = GraspDataset(tiny, "train", completed_labels=True)
    added = 0
    for scene, objects in enumerate(plain.object_rects):
        for k, rects in enumerate(objects):
            dense = done.object_rects[scene][k]
            np.testing.assert_array_equal(dense[: len(rects)], rects)
            assert done.object_parts[scene][k][: len(rects)] == plain.object_parts[scene][k]
            added += len(dense) - len(rects)
    assert added > 0
    for i in range(len(plain)):
        # Maps of the named part: the completed ones cover every annotated positive.
        before, after = plain.maps(i)[0] > 0, done.maps(i)[0] > 0
        assert (after | ~before).all() and after.sum() >= before.sum()
        parts = set(done.object_parts[done.samples[i]["scene"]][done.samples[i]["object"]])
        assert len(done.train_rects(i)) >= len(plain.train_rects(i)) and parts
