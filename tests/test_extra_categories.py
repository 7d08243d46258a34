"""Train-only categories: kept out of the benchmark, drawn only where asked."""

import gymnasium as gym
import numpy as np
import pytest
import torch
import torch.nn.functional as F

import s2g_bench  # noqa: F401
from s2g_bench.data.generate import DataConfig, generate
from s2g_bench.data.shards import read_json_array
from s2g_bench.errors import ConfigError
from s2g_bench.models.text_encoder import mean_pool, shared_text_encoder
from s2g_bench.models.vocabulary import benchmark_words
from s2g_bench.sim.objects import categories, category_info

ENV_IDS = ["S2G-SingleObject-v0", "S2G-MultiObject-v0"]


def test_extra_names_share_no_word_with_unseen_names():
    unseen = benchmark_words([]) - {
        w
        for c in categories("seen")
        for t in category_info(c).spoken_names
        for w in t.replace("-", " ").split()
    }
    for name in categories("extra"):
        for spoken in category_info(name).spoken_names:
            assert not set(spoken.replace("-", " ").split()) & unseen, spoken


def _names(split: str) -> dict[str, torch.Tensor]:
    """Each category's spoken names as unit MiniLM sentence embeddings (n, 384)."""
    enc = shared_text_encoder()
    out = {}
    for c in categories(split):
        tokens, mask = enc.tokens(list(category_info(c).spoken_names))
        out[c] = F.normalize(mean_pool(tokens, mask), dim=1)
    return out


def test_no_extra_name_is_nearer_an_unseen_name_than_the_seen_ones():
    # The selection rule of assets/objects/README.md: an extra category may not become the
    # nearest trained name of an unseen category, so it cannot stand in for one.
    seen = torch.cat(list(_names("seen").values()))
    for u, names in _names("unseen").items():
        nearest_seen = float((names @ seen.T).max())
        for e, extra in _names("extra").items():
            assert float((names @ extra.T).max()) < nearest_seen, (u, e)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_envs_draw_extras_only_when_asked(env_id):
    extra = set(categories("extra"))
    drawn = {True: set(), False: set()}
    for asked in (False, True):
        env = gym.make(
            env_id, speech=False, resolution=64, num_objects=[5, 6], extra_categories=asked
        )
        for seed in range(6):
            env.reset(seed=seed)
            drawn[asked] |= {o.category for o in env.unwrapped.world.layout.objects}
        env.close()
    assert not drawn[False] & extra and drawn[True] & extra
    assert drawn[True] <= extra | set(categories("seen"))
    with pytest.raises(ConfigError, match="train-only"):
        gym.make(env_id, speech=False, object_split="all", extra_categories=True)


def test_extras_only_in_train_scenes(tmp_path):
    assert "extra_categories" not in DataConfig().to_json()  # older datasets keep their config
    samples = {"train": 12, "val": 2, "test": 4}
    plain = DataConfig(samples=samples, samples_per_shard=6)
    extra = DataConfig(samples=samples, samples_per_shard=6, extra_categories=True)
    generate(tmp_path / "plain", plain, progress=False)
    manifest = generate(tmp_path / "extra", extra, progress=False)
    for name in ("val-0000.npz", "test-0000.npz"):  # the splits scored are unchanged
        assert (tmp_path / "extra" / name).read_bytes() == (tmp_path / "plain" / name).read_bytes()
    assert manifest["config"]["extra_categories"] is True
    found = 0
    for index in range(2):
        with np.load(tmp_path / "extra" / f"train-{index:04d}.npz") as z:
            meta = read_json_array(z["meta"])
        for s in meta["samples"]:
            if s["target"] in categories("extra"):
                found += 1
                assert s["category_split"] == "extra"
                names = category_info(s["target"]).spoken_names
                assert any(n in s["instruction"] for n in names)
    assert found and found == manifest["counts"]["train"]["extra"]
