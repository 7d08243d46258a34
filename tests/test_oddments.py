"""Objects of no category in training scenes: the objects, layouts, envs and dataset."""

import json
import re

import gymnasium as gym
import numpy as np
import pytest

import s2g_bench  # noqa: F401
from s2g_bench.data.generate import DataConfig, generate, oddment_words
from s2g_bench.data.shards import read_json_array
from s2g_bench.errors import ConfigError
from s2g_bench.sim import humanoid
from s2g_bench.sim.layout import Region, sample_layout
from s2g_bench.sim.objects import categories, load_categories
from s2g_bench.sim.objects.oddments import ODDMENT, sample_oddment


def test_oddments_are_seeded_varied_and_graspable():
    a = sample_oddment(np.random.default_rng(3))
    b = sample_oddment(np.random.default_rng(3))
    assert a.category == ODDMENT
    assert all(
        np.array_equal(p.vertices, q.vertices)
        for pa, pb in zip(a.parts, b.parts, strict=True)
        for p, q in zip(pa.pieces, pb.pieces, strict=True)
    )
    heights = set()
    for seed in range(40):
        inst = sample_oddment(np.random.default_rng(seed))
        assert inst.grasps, f"oddment {seed} has no feasible grasp"
        assert {p.name for p in inst.parts} <= {"body", "attachment"}
        heights.add(round(inst.height, 3))
    assert len(heights) > 30  # no two alike


def _layout(seed, oddments=None):
    ws = humanoid.WORKSPACE
    table = Region((0.18, 0.58), (-0.3, 0.3))
    kw = {} if oddments is None else {"oddments": oddments}
    args = (categories("seen"), 4, Region(ws.x, ws.y), table, humanoid.TABLE_HEIGHT)
    return sample_layout(np.random.default_rng(seed), *args, **kw)


def test_layouts_without_oddments_draw_as_before_and_with_them_end_with_them():
    for seed in range(3):
        plain, zero = _layout(seed), _layout(seed, 0)
        assert [o.category for o in plain.objects] == [o.category for o in zero.objects]
        assert all(
            np.array_equal(p.position, z.position)
            for p, z in zip(plain.objects, zero.objects, strict=True)
        )
        odd = [o.category for o in _layout(seed, 2).objects]
        assert odd[2:] == [ODDMENT, ODDMENT] and len(set(odd[:2])) == 2
    with pytest.raises(ConfigError, match="oddments"):
        _layout(0, 4)


@pytest.mark.parametrize("env_id", ["S2G-SingleObject-v0", "S2G-MultiObject-v0"])
def test_envs_never_name_an_oddment(env_id):
    # The multi-object task names up to 3 objects: oddments come on top of those.
    env = gym.make(env_id, speech=False, resolution=64, num_objects=[4, 5], oddments=1)
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        scene = [o.category for o in env.unwrapped.world.layout.objects]
        assert scene.count(ODDMENT) == 1
        targets = [env.unwrapped._category(t) for t in env.unwrapped.targets]
        assert ODDMENT not in targets and "oddment" not in obs["instruction"]
    env.close()
    with pytest.raises(ConfigError, match="oddments"):
        gym.make(env_id, speech=False, num_objects=[1, 2], oddments=2)


def test_oddment_words_name_nothing_in_the_benchmark():
    words = set(oddment_words())
    spoken = []
    for c in load_categories():
        spoken += [c.name.replace("_", " "), c.display_name, *c.synonyms, *c.parts]
    for word in {w for t in spoken for w in re.findall(r"[a-z]+", t.lower())}:
        assert word not in words, word
    assert {"grasp", "pick", "handle"}.isdisjoint(words) and len(words) > 1000


def test_datasets_without_oddments_keep_their_config():
    assert "oddments" not in DataConfig().to_json()
    assert DataConfig(oddments=1).to_json()["oddments"] == 1
    with pytest.raises(ConfigError, match="oddments"):
        DataConfig(oddments=6)


def test_oddments_only_in_train_scenes_and_named_by_novel_words(tmp_path):
    samples = {"train": 12, "val": 2, "test": 4}
    plain = DataConfig(samples=samples, samples_per_shard=6)
    odd = DataConfig(samples=samples, samples_per_shard=6, oddments=1, oddment_samples=1.0)
    generate(tmp_path / "plain", plain, progress=False)
    manifest = generate(tmp_path / "odd", odd, progress=False)
    for name in ("val-0000.npz", "test-0000.npz"):  # the splits scored are unchanged
        assert (tmp_path / "odd" / name).read_bytes() == (tmp_path / "plain" / name).read_bytes()
    assert manifest["counts"]["train"]["none"] > 0
    words = set(oddment_words())
    found = 0
    for index in range(2):
        with np.load(tmp_path / "odd" / f"train-{index:04d}.npz") as z:
            meta = read_json_array(z["meta"])
        for s in meta["samples"]:
            scene = meta["scene_objects"][s["scene"]]
            assert scene[s["object"]] == s["target"]
            if s["target"] == ODDMENT:
                found += 1
                assert s["category_split"] == "none" and s["instruction"].split()[-1] in words
        assert all(o.count(ODDMENT) == (len(o) > 1) for o in meta["scene_objects"])
    assert found == manifest["counts"]["train"]["none"]
    assert json.loads((tmp_path / "odd" / "config.json").read_text())["oddments"] == 1
