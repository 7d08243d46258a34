"""``keyword-teacher``: the shipped text teacher, told only which object to grasp.

A text policy (it reads the true command, never the speech): from the current target's command
(:func:`~s2g_bench.policies.teacher_policies.sub_command`) it keeps the first object phrase the
catalog knows after a "the" (a display name or synonym, the longest where several fit) and
hands the teacher ``"grasp the <object>"``, so the part ("by its handle") and the wording are
dropped. Beside ``text-oracle``, the same teacher on the whole command, it shows what the rest
of the command is worth. A command that names no known object is passed on whole.
"""

from __future__ import annotations

import re
import time
from functools import lru_cache
from pathlib import Path
from typing import Any

from s2g_bench.policies import GraspPolicy, PolicyInput, PolicyOutput
from s2g_bench.policies.base import elapsed_ms
from s2g_bench.policies.teacher_policies import load as load_teacher_policy
from s2g_bench.policies.teacher_policies import sub_command
from s2g_bench.sim.catalog import load_categories


@lru_cache(maxsize=1)
def _object_phrases() -> re.Pattern[str]:
    """A pattern of "the <object>" for every object phrase of the catalog, longest first, as
    whole words (every command template says "the {obj}": "can you lift the pen" names a pen,
    not a can)."""
    phrases = {" ".join(p.lower().split()) for c in load_categories() for p in c.phrases}
    alternatives = "|".join(re.escape(p) for p in sorted(phrases, key=len, reverse=True))
    return re.compile(rf"(?<![\w'-])the ({alternatives})(?![\w'-])")


def keyword_command(command: str) -> str:
    """``"grasp the mug by its handle"`` -> ``"grasp the mug"`` (a normalised command in)."""
    found = _object_phrases().search(command)
    return command if found is None else f"grasp the {found.group(1)}"


class KeywordPolicy(GraspPolicy):
    """The teacher on the object phrase of the command alone.

    Args:
        name: The registry name (the entry point's).
        card: Its ``card.json``.
        teacher: The shipped text teacher behind the policy interface (a ``text-oracle``).
    """

    def __init__(self, name: str, card: dict[str, Any], teacher: GraspPolicy) -> None:
        super().__init__(name, "text", card)
        self.teacher = teacher

    def act(self, inp: PolicyInput) -> PolicyOutput:
        start = time.perf_counter()
        command = keyword_command(sub_command(inp.instruction, inp.step))
        before = elapsed_ms(start)  # the keyword match, counted in both latencies
        out = self.teacher.act(PolicyInput(inp.image, instruction=command, seed=inp.seed))
        cls_ms = None if out.cls_ms is None else before + out.cls_ms
        return PolicyOutput(out.rect, out.maps, None, cls_ms, elapsed_ms(start))


def load(name: str, folder: Path, card: dict[str, Any]) -> KeywordPolicy:
    """The loader the card names: the teacher its ``detector`` key names (a policies/ folder)."""
    text_oracle = {"kind": "text-oracle", "detector": card.get("detector", "teacher")}
    return KeywordPolicy(name, card, load_teacher_policy(name, folder, text_oracle))
