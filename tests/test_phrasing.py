"""The everyday phrasing tier: commands the grammar does not generate, for evaluation only."""

import numpy as np
import pytest

from s2g_bench.errors import ConfigError
from s2g_bench.sim.catalog import load_categories
from s2g_bench.speech.commands import (
    GRAMMAR,
    TEMPLATES,
    Target,
    jsgf_grammar,
    rephrase,
    sample_commands,
    vocabulary,
)


def test_everyday_commands_are_seeded_and_outside_the_grammar():
    cats = load_categories()
    a = [c.text for c in sample_commands(40, 9, cats, phrasing="everyday")]
    assert a == [c.text for c in sample_commands(40, 9, cats, phrasing="everyday")]
    grammar = {t for p in GRAMMAR for group in TEMPLATES[p].values() for t in group}
    assert not grammar & {t for group in TEMPLATES["everyday"].values() for t in group}
    words = set(vocabulary(cats))
    assert "please" in words and "um" not in words  # the grammar's words only ("please take")
    assert "could you please hand me" not in jsgf_grammar(cats)
    for group in TEMPLATES["everyday"]["sequence"]:  # the envs extend these to three targets
        assert group.endswith("{obj2}")


def test_rephrase_names_the_targets():
    cats = load_categories()
    rng = np.random.default_rng(0)
    part = rephrase([Target("mug", "handle")], cats, rng)
    assert "handle" in part and any(p in part for p in ("mug", "coffee mug", "cup"))
    two = rephrase([Target("banana"), Target("bowl")], cats, rng)
    assert "banana" in two and "bowl" in two
    train = rephrase([Target("banana")], cats, rng, "train")
    assert train in {t.format(obj="banana") for t in TEMPLATES["train"]["object"]}
    with pytest.raises(ConfigError, match="phrasing"):
        rephrase([Target("banana")], cats, rng, "shouted")  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="unknown category"):
        rephrase([Target("unicorn")], cats, rng)
