"""Recipes: each shipped card's training config is its recipe, and every recipe trains.

The recipes under ``recipes/`` are data; these tests keep them and the cards in step and run
each one for an epoch at tiny size through the training commands. A recipe marked ``shipped =
false`` (its policy not trained yet) has no card to match, but trains like the others.
"""

import hashlib
import json

import pytest

from s2g_bench.cli import main
from s2g_bench.errors import ConfigError
from s2g_bench.paths import policies_dir, recipes_dir
from s2g_bench.train.recipe import known_recipes, load_recipe, parse_override, shipped_recipes

RECIPES = known_recipes()
SHIPPED = shipped_recipes()
TEACHERS = [name for name in RECIPES if name.startswith("teacher")]
STUDENTS = [name for name in RECIPES if not name.startswith("teacher")]


def _kind(name: str) -> str:
    return "teacher" if name in TEACHERS else "student"


def test_every_trained_policy_has_a_recipe():
    trained = {p.parent.name for p in policies_dir().glob("*/model.safetensors")}
    assert trained == set(SHIPPED)
    for name in set(RECIPES) - set(SHIPPED):  # prepared, not trained yet
        assert not load_recipe(name, _kind(name)).shipped


@pytest.mark.parametrize("name", SHIPPED)
def test_recipe_gives_the_card_config(name):
    """``--recipe NAME`` builds exactly the config the shipped card records, and the card
    names the recipe and its sha256."""
    from s2g_bench.student.train import StudentTrainConfig
    from s2g_bench.train.teacher import TrainConfig

    card = json.loads((policies_dir() / name / "card.json").read_text())
    recipe = load_recipe(name, _kind(name))
    config_class = TrainConfig if _kind(name) == "teacher" else StudentTrainConfig
    machine = {"data": card["train"]["data"], "out": card["train"]["out"]}
    built = config_class.from_json({**recipe.config, **machine}).to_json()
    assert json.loads(json.dumps(built)) == card["train"]
    digest = hashlib.sha256((recipes_dir() / f"{name}.toml").read_bytes()).hexdigest()
    assert card["recipe"] == {"name": name, "sha256": digest} == recipe.card_record()
    assert card["description"] == recipe.description


def test_overrides_and_refusals():
    recipe = load_recipe("teacher", "teacher", ("model.widths=[8, 8, 16, 16]", "hflip=false"))
    assert recipe.config["model"]["widths"] == [8, 8, 16, 16] and recipe.config["hflip"] is False
    assert recipe.card_record()["overrides"] == ["model.widths=[8, 8, 16, 16]", "hflip=false"]
    assert parse_override("teacher=my-teacher") == ("teacher", "my-teacher")
    for bad in ("nokey", "=1", "a..b=1"):
        with pytest.raises(ConfigError, match="KEY=VALUE"):
            parse_override(bad)
    with pytest.raises(ConfigError, match="not a table"):
        load_recipe("teacher", "teacher", ("lr.x=1",))
    with pytest.raises(ConfigError, match="not found"):
        load_recipe("no-such-recipe", "teacher")
    with pytest.raises(ConfigError, match="kind is 'teacher'"):
        load_recipe("teacher", "student")


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A 6-sample dataset and a tiny exported teacher (for the students' recipes)."""
    from s2g_bench.data.generate import DataConfig, generate

    root = tmp_path_factory.mktemp("recipes")
    samples = {"train": 6, "val": 2, "test": 0}
    generate(root / "data", DataConfig(samples=samples, samples_per_shard=6), progress=False)
    small = ["--epochs", "1", "--threads", "1", "--set", "val_limit=2", "--quiet"]
    teacher = ["train-teacher", "--data", str(root / "data"), "--out", str(root / "t"), *small]
    tiny_net = ["--set", "model.widths=[4, 8, 8, 16]", "--export", str(root / "teacher")]
    assert main([*teacher, *tiny_net]) == 0
    return root, small


@pytest.mark.parametrize("name", TEACHERS)
def test_teacher_recipe_trains_at_tiny_size(tiny, name):
    root, small = tiny
    out = root / f"run-{name}"
    args = ["train-teacher", "--recipe", name, "--data", str(root / "data"), "--out", str(out)]
    assert main([*args, *small, "--set", "model.widths=[4, 8, 8, 16]", "--batch-size", "4"]) == 0
    stored = json.loads((out / "ckpt-000.json").read_text())["train_config"]
    recipe = load_recipe(name, "teacher").config
    assert stored["model"]["use_language"] == recipe["model"]["use_language"]
    assert stored["hflip"] == recipe["hflip"] and stored["batch_size"] == 4


@pytest.mark.parametrize("name", STUDENTS)
def test_student_recipe_trains_at_tiny_size(tiny, name):
    root, small = tiny
    out, export = root / f"run-{name}", root / f"policy-{name}"
    args = ["train-student", "--recipe", name, "--data", str(root / "data"), "--out", str(out)]
    tiny_run = ["--teacher", str(root / "teacher"), "--speech-samples", "6", "--batch-size", "4"]
    assert main([*args, *small, *tiny_run, "--export", str(export)]) == 0
    card = json.loads((export / "card.json").read_text())
    recipe = load_recipe(name, "student").config
    assert card["train"]["model"] == recipe["model"] and card["train"]["speech_samples"] == 6
    for key in ("voices", "speaker_augment"):  # the voice-diverse recipe's, absent elsewhere
        assert card["train"].get(key) == recipe.get(key)
    assert card["recipe"]["name"] == name and "--speech-samples" in card["command"]
    assert card["loader"] == "s2g_bench.policies.student_policy:load"  # evaluate can load it
    assert any(o.startswith("speech_samples=") for o in card["recipe"]["overrides"])
