"""Super-category commands for training the teacher (``--group-commands``)."""

import pytest

from s2g_bench.models.vocabulary import benchmark_words
from s2g_bench.train.group_commands import GROUP_PHRASES, group_instruction, group_instructions


def test_no_phrase_holds_a_category_word():
    """A phrase must not leak any category's name or synonym, unseen ones above all."""
    names = benchmark_words([])
    for group, phrases in GROUP_PHRASES.items():
        for phrase in phrases:
            assert not set(phrase.split()) & names, (group, phrase)


def test_the_spoken_name_is_replaced_once():
    assert group_instruction("grab the cardboard box by the body", "box", "office supply") == (
        "grab the office supply by the body"
    )
    # The longest spoken name wins ("table knife", not "knife").
    assert group_instruction("pick up the table knife", "knife", "eating utensil") == (
        "pick up the eating utensil"
    )
    assert group_instruction("grasp the spoon", "knife", "eating utensil") is None


def test_group_commands_only_where_the_target_is_its_groups_one_object():
    scenes = [["hammer", "apple"], ["hammer", "screwdriver"], ["sponge", "apple"]]
    samples = [
        {"target": "hammer", "scene": 0, "instruction": "grasp the hammer by its handle"},
        {"target": "hammer", "scene": 1, "instruction": "grasp the hammer"},  # two tools
        {"target": "sponge", "scene": 2, "instruction": "grasp the sponge"},  # household: none
        {"target": "apple", "scene": 2, "instruction": "grasp the apple"},
    ]
    out = group_instructions(samples, scenes, seed=0)
    assert out[1] is None and out[2] is None
    assert out[0] in {f"grasp the {p} by its handle" for p in GROUP_PHRASES["tools"]}
    assert out[3] in {f"grasp the {p}" for p in GROUP_PHRASES["produce"]}
    assert group_instructions(samples, scenes, seed=0) == out  # seeded


@pytest.mark.parametrize("bad", [-0.1, 1.5])
def test_the_share_is_checked(bad):
    from s2g_bench.errors import ConfigError
    from s2g_bench.train.teacher import TrainConfig, train_teacher

    with pytest.raises(ConfigError, match="group_commands"):
        train_teacher(TrainConfig(data="unused", out="unused", group_commands=bad), progress=False)
