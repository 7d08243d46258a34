"""Commands: grammar, phrasing split, determinism, and a JSGF grammar pocketsphinx accepts."""

import numpy as np
import pytest

from s2g_bench.errors import AssetError, ConfigError
from s2g_bench.sim.catalog import Category, load_categories
from s2g_bench.speech.commands import (
    TEMPLATES,
    jsgf_grammar,
    sample_command,
    sample_commands,
    vocabulary,
)

FALLBACK = [  # used only until assets/objects/categories.json exists
    Category("mug", "mug", ("coffee mug",), ("handle", "body")),
    Category("teddy_bear", "teddy bear", ("bear",), ("head",)),
    Category("banana", "banana"),
    Category("spoon", "spoon", (), ("bowl", "handle")),
    Category("headphones", "headphones", (), ("ear_cup",)),
]


def categories() -> list[Category]:
    try:
        return load_categories()
    except AssetError:
        return FALLBACK


def test_train_and_heldout_templates_are_disjoint():
    for kind in ("object", "part", "sequence"):
        assert not set(TEMPLATES["train"][kind]) & set(TEMPLATES["heldout"][kind])


def test_commands_are_reproducible_and_well_formed():
    cats = categories()
    a, b = sample_commands(50, 3, cats), sample_commands(50, 3, cats)
    assert a == b
    assert a != sample_commands(50, 4, cats)
    names = {c.name: c for c in cats}
    kinds = set()
    for cmd in a:
        assert (
            cmd.template
            in TEMPLATES["train"]["object"]
            + TEMPLATES["train"]["part"]
            + TEMPLATES["train"]["sequence"]
        )
        for t in cmd.targets:
            assert t.category in names
            if t.part is not None:
                assert t.part in names[t.category].grasp_parts
                assert t.part.replace("_", " ") in cmd.text
        kinds.add(len(cmd.targets))
    assert kinds == {1, 2}


def test_paper_examples_come_out_of_the_grammar():
    cats = FALLBACK
    rng = np.random.default_rng(0)
    texts = {sample_command(rng, cats, kind="part").text for _ in range(300)}
    assert "grasp the mug by its handle" in texts
    assert "pick up the headphones by its ear cup" in texts  # part ids are spoken with spaces
    seqs = {sample_command(rng, cats, kind="sequence").text for _ in range(500)}
    assert "grasp the bear then the banana" in seqs


def test_heldout_phrasing_uses_heldout_templates():
    for cmd in sample_commands(20, 0, FALLBACK, phrasing="heldout"):
        assert cmd.phrasing == "heldout"
        assert any(cmd.template in v for v in TEMPLATES["heldout"].values())
    with pytest.raises(ConfigError):
        sample_commands(1, 0, FALLBACK, phrasing="test")  # type: ignore[arg-type]


def test_vocabulary_and_grammar_accept_every_sampled_command():
    from pocketsphinx import Decoder

    cats = FALLBACK
    vocab = set(vocabulary(cats))
    decoder = Decoder(samprate=16000, lm=None, loglevel="FATAL")
    decoder.add_jsgf_string("commands", jsgf_grammar(cats))  # raises ValueError if malformed
    for cmd in sample_commands(40, 1, cats) + sample_commands(20, 1, cats, phrasing="heldout"):
        assert set(cmd.text.split()) <= vocab
    assert "<o_teddy_bear> = (teddy bear | bear);" in jsgf_grammar(cats)
    assert "ear cup" in jsgf_grammar(cats)
