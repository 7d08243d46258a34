"""A test policy that can kill its own process mid-run, for the resume and Ray tests.

``fragile`` draws the ``random`` policy's rectangles (same card keys, same seeds, so its rows
are a function of the item alone). With ``S2G_TEST_KILL_AT=N`` and ``S2G_TEST_KILL_MARKER``
set, the process that makes its N-th call (the warm-up is call 1) creates the marker file and
sends itself SIGKILL, as ``kill -9`` would: once for the whole run, since the marker can be
created once. ``S2G_TEST_SLOW_S`` makes every call sleep, so that a run lasts long enough to
see its progress. The variables reach Ray workers too (``S2G_*`` are passed on).
"""

import json
from pathlib import Path

TINY_TOML = """
name = "tiny-fragile"
seed = 3
reruns = 2
policies = ["gt-oracle"]
conditions = [
  { voice = "joe", acoustic = "clean", camera = "none" },
  { voice = "joe_deep", acoustic = "babble", camera = "mild" },
]
[detection]
items = 4
[execution]
episodes = 1
resolution = 96
"""

MODULE = """
import os
import signal
import time

from s2g_bench.policies.simple import RandomPolicy


class FragilePolicy(RandomPolicy):
    calls = 0

    def act(self, inp):
        FragilePolicy.calls += 1
        marker = os.environ.get("S2G_TEST_KILL_MARKER")
        if marker and FragilePolicy.calls == int(os.environ.get("S2G_TEST_KILL_AT", "0")):
            try:
                os.close(os.open(marker, os.O_CREAT | os.O_EXCL))
            except FileExistsError:
                pass
            else:
                os.kill(os.getpid(), signal.SIGKILL)
        time.sleep(float(os.environ.get("S2G_TEST_SLOW_S", "0")))
        return super().act(inp)


def load(name, folder, card):
    return FragilePolicy(name, card)
"""


def write_fragile(root: Path, module: str) -> tuple[Path, Path]:
    """``root/fragile/`` (the policy folder, its loader in ``module``, a name no other test
    module imports) and ``root/tiny.toml`` (gt-oracle beside it, once ``--policy-dir`` adds
    it): 2 re-runs x 2 conditions x (4 items + 2 episodes)."""
    folder = root / "fragile"
    folder.mkdir(parents=True)
    (folder / f"{module}.py").write_text(MODULE)
    card = {
        "name": "fragile",
        "kind": "random",
        "modality": "none",
        "description": "random, able to kill its own process (tests only).",
        "loader": f"{module}:load",
    }
    (folder / "card.json").write_text(json.dumps(card))
    suite = root / "tiny.toml"
    suite.write_text(TINY_TOML)
    return folder, suite
