"""Seen categories never named in training (``--unnamed-categories``)."""

import pytest

from s2g_bench.errors import ConfigError
from s2g_bench.models.vocabulary import benchmark_words
from s2g_bench.sim.objects import categories
from s2g_bench.train.unnamed_categories import unnamed_categories, unnamed_instructions


def test_the_draw_is_seen_categories_and_seeded():
    drawn = unnamed_categories(6, seed=0)
    assert len(set(drawn)) == 6 and set(drawn) <= set(categories("seen"))
    assert unnamed_categories(6, seed=0) == drawn
    assert unnamed_categories(6, seed=1) != drawn
    assert unnamed_categories(0, seed=0) == ()


@pytest.mark.parametrize("bad", [-1, len(categories("seen"))])
def test_the_count_is_checked(bad):
    with pytest.raises(ConfigError, match="unnamed_categories"):
        unnamed_categories(bad, seed=0)


def test_only_the_unnamed_targets_lose_their_name():
    samples = [
        {"target": "hammer", "instruction": "grasp the hammer by its handle"},
        {"target": "apple", "instruction": "grasp the apple"},
        {"target": "knife", "instruction": "pick up the table knife"},
    ]
    out = unnamed_instructions(samples, ["hammer", "knife"], seed=0)
    assert out[1] is None
    assert out[0].startswith("grasp the ") and out[0].endswith(" by its handle")
    assert out[2].startswith("pick up the ")
    known = benchmark_words(s["instruction"] for s in samples)
    for text, sample in ((out[0], samples[0]), (out[2], samples[2])):
        word = text.removeprefix("grasp the ").removeprefix("pick up the ").split()[0]
        assert word not in known, (word, sample)  # names nothing in the benchmark
    assert unnamed_instructions(samples, ["hammer", "knife"], seed=0) == out  # seeded


def test_a_run_checks_the_count_before_reading_data():
    from s2g_bench.train.teacher import TrainConfig, train_teacher

    with pytest.raises(ConfigError, match="unnamed_categories"):
        train_teacher(
            TrainConfig(data="unused", out="unused", unnamed_categories=99), progress=False
        )
