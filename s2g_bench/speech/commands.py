"""Spoken grasp commands: a grammar over the object library, split into phrasings.

A command names one target ("pick up the banana", "grasp the mug by its handle") or a sequence
of two ("grasp the bear then the bottle", the paper's multi-object case). Objects are spoken by
their display name or a synonym, parts by the category's ``grasp_parts``. The templates come in
three sets: ``train`` phrasings, used to make training data, ``heldout`` phrasings, kept for
evaluating generalisation to wordings a policy has never heard, and ``everyday`` phrasings, an
evaluation tier of commands as people say them and the grammar does not generate: paraphrases,
politeness, fillers, the object first ("could you please hand me the mug", "um, the banana,
grab it"). The grammar proper is ``train`` + ``heldout`` (:data:`GRAMMAR`): the vocabulary and
the JSGF grammar of the pocketsphinx cascade are made from those alone.

The categories are the object library's (:func:`~s2g_bench.sim.catalog.load_categories`
reads ``assets/objects/categories.json``), or any list of :class:`~s2g_bench.sim.catalog.Category`.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from s2g_bench.errors import ConfigError
from s2g_bench.sim.catalog import Category

Phrasing = Literal["train", "heldout", "everyday"]
GRAMMAR: tuple[Phrasing, ...] = ("train", "heldout")  # what the ASR vocabulary and grammar cover

# {obj} is an object phrase, {part} one of its grasp parts, {obj2} a second object.
TEMPLATES: dict[Phrasing, dict[str, tuple[str, ...]]] = {
    "train": {
        "object": ("pick up the {obj}", "grasp the {obj}", "grab the {obj}"),
        "part": (
            "grasp the {obj} by its {part}",
            "pick up the {obj} by its {part}",
            "grab the {obj} by the {part}",
            "hold the {obj} by its {part}",
        ),
        "sequence": ("grasp the {obj} then the {obj2}", "pick up the {obj} and then the {obj2}"),
    },
    "heldout": {
        "object": ("please take the {obj}", "can you lift the {obj}"),
        "part": ("grasp the {obj} at its {part}", "take hold of the {obj} by the {part}"),
        "sequence": ("first grab the {obj} and after that the {obj2}",),
    },
    # Evaluation only. A sequence template ends with {obj2}, so the envs can extend it to a
    # third target with its connector.
    "everyday": {
        "object": (
            "could you please hand me the {obj}",
            "um, the {obj}, grab it",
            "I need the {obj}, can you get it for me",
            "would you mind passing me the {obj}",
            "hey, get me that {obj} please",
            "uh, pick the {obj} up for me, thanks",
        ),
        "part": (
            "could you grab the {obj}, holding it by the {part}",
            "um, take the {obj} by its {part} please",
            "the {obj}, I want you to hold it by the {part}",
            "please pick the {obj} up, you know, by the {part}",
            "would you lift the {obj} for me by its {part}",
        ),
        "sequence": (
            "could you get me the {obj} and after that the {obj2}",
            "um, the {obj} first, then the {obj2}",
            "please bring me the {obj}, and then the {obj2}",
        ),
    },
}


def spoken(name: str) -> str:
    """A part or object identifier as said: ``"ear_cup"`` -> ``"ear cup"``."""
    return " ".join(name.replace("_", " ").split())


def words(phrase: str) -> list[str]:
    """The words of a phrase as an ASR writes them: ``"felt-tip pen"`` -> felt, tip, pen."""
    return re.sub(r"[-_]", " ", phrase.lower()).split()


@dataclass(frozen=True)
class Target:
    category: str  # Category.name
    part: str | None = None  # a grasp part, or None for "anywhere"


@dataclass(frozen=True)
class Command:
    """One command: its text and what it asks for."""

    text: str
    targets: tuple[Target, ...]
    template: str  # the template it was made from
    phrasing: Phrasing


def _pick(rng: np.random.Generator, items: Sequence[str]) -> str:
    return items[int(rng.integers(len(items)))]


def sample_command(
    rng: np.random.Generator,
    categories: Sequence[Category],
    *,
    phrasing: Phrasing = "train",
    kind: Literal["object", "part", "sequence"] | None = None,
) -> Command:
    """Draws one command.

    Args:
        rng: the random generator (the only source of randomness).
        categories: the objects that may be named.
        phrasing: ``"train"``, ``"heldout"`` or ``"everyday"`` templates.
        kind: ``"object"``, ``"part"`` or ``"sequence"``; None draws object 30%, part 50%,
            sequence 20% (part only where the category has grasp parts).
    """
    if phrasing not in TEMPLATES:
        raise ConfigError(f"phrasing must be one of {tuple(TEMPLATES)}, got {phrasing!r}")
    if not categories:
        raise ConfigError("no categories to make commands from")
    if kind is None:
        kinds: tuple[Literal["object", "part", "sequence"], ...] = ("object", "part", "sequence")
        kind = kinds[int(rng.choice(3, p=[0.3, 0.5, 0.2]))]
    if kind == "sequence" and len(categories) < 2:
        kind = "object"
    first = categories[int(rng.integers(len(categories)))]
    if kind == "part" and not first.grasp_parts:
        kind = "object"
    template = _pick(rng, TEMPLATES[phrasing][kind])
    obj = _pick(rng, first.phrases)
    if kind == "part":
        part = _pick(rng, first.grasp_parts)
        text = template.format(obj=obj, part=spoken(part))
        return Command(text, (Target(first.name, part),), template, phrasing)
    if kind == "sequence":
        others = [c for c in categories if c.name != first.name]
        second = others[int(rng.integers(len(others)))]
        text = template.format(obj=obj, obj2=_pick(rng, second.phrases))
        return Command(text, (Target(first.name), Target(second.name)), template, phrasing)
    return Command(template.format(obj=obj), (Target(first.name),), template, phrasing)


def sample_commands(
    n: int,
    seed: int,
    categories: Sequence[Category],
    *,
    phrasing: Phrasing = "train",
) -> list[Command]:
    """``n`` commands drawn with ``np.random.default_rng(seed)``."""
    rng = np.random.default_rng(seed)
    return [sample_command(rng, categories, phrasing=phrasing) for _ in range(n)]


def rephrase(
    targets: Sequence[Target],
    categories: Sequence[Category],
    rng: np.random.Generator,
    phrasing: Phrasing = "everyday",
) -> str:
    """A command for the given targets in ``phrasing``'s templates, names drawn from ``rng``:
    an object or part command for one target (its part when it has one), a sequence for two
    (``"um, the mug first, then the bowl"`` for a mug and a bowl)."""
    if phrasing not in TEMPLATES:
        raise ConfigError(f"phrasing must be one of {tuple(TEMPLATES)}, got {phrasing!r}")
    if not 1 <= len(targets) <= 2:
        raise ConfigError(f"rephrase takes one or two targets, got {len(targets)}")
    by_name = {c.name: c for c in categories}
    for t in targets:
        if t.category not in by_name:
            raise ConfigError(f"unknown category {t.category!r} in the targets")
    first = by_name[targets[0].category]
    kind = "sequence" if len(targets) == 2 else "part" if targets[0].part else "object"
    template = _pick(rng, TEMPLATES[phrasing][kind])
    obj = _pick(rng, first.phrases)
    if kind == "sequence":
        return template.format(obj=obj, obj2=_pick(rng, by_name[targets[1].category].phrases))
    return template.format(obj=obj, part=spoken(targets[0].part or ""))


def vocabulary(categories: Sequence[Category]) -> list[str]:
    """Every word the grammar's templates (:data:`GRAMMAR`) can produce, sorted (for ASR
    prompts and dictionaries)."""
    out: set[str] = set()
    for phrasing in GRAMMAR:
        for templates in TEMPLATES[phrasing].values():
            for t in templates:
                out.update(w for w in t.split() if not w.startswith("{"))
    for c in categories:
        for phrase in (*c.phrases, *c.grasp_parts):
            out.update(words(phrase))
    return sorted(out)


def jsgf_grammar(categories: Sequence[Category], name: str = "commands") -> str:
    """A JSGF grammar accepting exactly the commands of the grammar's templates
    (:data:`GRAMMAR`) over every category."""

    def alt(items: Sequence[str]) -> str:
        return "(" + " | ".join(dict.fromkeys(items)) + ")"

    def said(items: Sequence[str]) -> list[str]:
        return [" ".join(words(i)) for i in items]

    lines = [f"#JSGF V1.0;\ngrammar {name};"]
    for c in categories:
        lines.append(f"<o_{c.name}> = {alt(said(c.phrases))};")
        if c.grasp_parts:
            lines.append(f"<p_{c.name}> = {alt(said(c.grasp_parts))};")
    objects = alt([f"<o_{c.name}>" for c in categories])
    rules = []
    for groups in (TEMPLATES[p] for p in GRAMMAR):
        rules += [t.replace("{obj}", objects) for t in groups["object"]]
        rules += [
            t.replace("{obj}", objects).replace("{obj2}", objects) for t in groups["sequence"]
        ]
        for t in groups["part"]:
            pre, rest = t.split("{obj}")
            mid, post = rest.split("{part}")
            body = [f"<o_{c.name}>{mid}<p_{c.name}>" for c in categories if c.grasp_parts]
            if body:
                rules.append(f"{pre}{alt(body)}{post}")
    lines.append(f"public <command> = {alt([' '.join(r.split()) for r in rules])};")
    return "\n".join(lines) + "\n"
