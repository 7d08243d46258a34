"""The benchmark's multi-object protocol: one utterance of the whole command, both rules scored.

Spy policies (written into ``tmp_path`` and added with ``add_policy_dir``) record every input the
evaluator hands them in a default multi-object run: each speech input must be the clip of the
whole command, and each text input the whole instruction; only ``speech_segments = "oracle"``
makes per-target clips. Runs are serial, at 96x96, with a policy that answers "no grasp", so
each episode's attempts cost no physics.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from s2g_bench.bench.evaluate import evaluate_suite
from s2g_bench.bench.suites import load_suite, parse_suite
from s2g_bench.errors import ConfigError, UnknownObjectError
from s2g_bench.policies import registry

SPY = """
import numpy as np

from s2g_bench.envs.actions import NO_GRASP
from s2g_bench.policies.base import GraspPolicy, PolicyOutput

SEEN = []  # (policy, instruction, speech, step) of every call after the warm-up


class Spy(GraspPolicy):
    warmed = False

    def warm_up(self, inp):
        self.warmed = True

    def act(self, inp):
        speech = None if inp.speech is None else inp.speech.copy()
        SEEN.append((self.name, inp.instruction, speech, inp.step))
        return PolicyOutput(NO_GRASP.copy(), grasp_ms=0.0)


def load(name, folder, card):
    return Spy(name, card["modality"], card)
"""


def _spies(root: Path) -> list[str]:
    """A speech spy and a text spy (its module reuses the first's, so they share one log)."""
    names = []
    for modality, module, code in (
        ("speech", "s2g_test_spy", SPY),
        ("text", "s2g_test_spy_text", "from s2g_test_spy import load  # noqa: F401\n"),
    ):
        folder = root / f"spy-{modality}"
        folder.mkdir(parents=True)
        (folder / f"{module}.py").write_text(code)
        card = {"kind": "spy", "modality": modality, "loader": f"{module}:load"}
        (folder / "card.json").write_text(json.dumps(card))
        names.append(registry.add_policy_dir(folder))
    return names


def _episodes(spoken: list[str]) -> list[str]:
    """The texts spoken for the episodes: the worker's warm-up command dropped."""
    return [t for t in spoken if t != "grasp the mug by its handle"]


def _suite(names: list[str], **execution) -> dict:
    return {
        "name": "spy",
        "seed": 1,
        "reruns": 1,
        "policies": names,
        "conditions": [{"voice": "joe", "acoustic": "clean", "camera": "none"}],
        "detection": {"items": 0},
        "execution": {
            "env": "S2G-MultiObject-v0",
            "episodes": 1,
            "resolution": 96,
            "object_splits": ["seen"],
            **execution,
        },
    }


@pytest.fixture(scope="module")
def spy_names(tmp_path_factory):
    """The two spies, added once (their module is imported once per process)."""
    names = _spies(tmp_path_factory.mktemp("spies"))
    yield names
    for name in names:
        registry.remove_policy_dir(name)


@pytest.fixture()
def spies(spy_names, monkeypatch):
    """The two spies, their call log, and every text the evaluator had spoken."""
    from s2g_bench.speech import speak

    names = spy_names
    spoken: list[str] = []
    real = speak.speak_command

    def recording(text, *args, **kwargs):
        spoken.append(text)
        return real(text, *args, **kwargs)

    monkeypatch.setattr(speak, "speak_command", recording)
    import s2g_test_spy

    s2g_test_spy.SEEN.clear()
    return names, s2g_test_spy.SEEN, spoken


def test_default_multi_object_inputs_are_the_whole_utterance(spies, tmp_path):
    from s2g_bench.speech.speak import speak_command

    names, seen, spoken = spies
    results = evaluate_suite(
        parse_suite(_suite(names)), tmp_path / "out", workers=1, progress=False
    )
    (row,) = [r for r in results["per_episode"] if r["policy"] == "spy-speech"]
    n = len(row["target"].split(","))
    assert row["order"] == "any" and row["steps"] == n + 1  # every attempt missed: n + 1 of them
    assert not row["success"] and not row["success_strict"] and row["held"] == ""
    assert _episodes(spoken) == [row["instruction"]]  # nothing segmented was synthesized
    whole, _ = speak_command(row["instruction"], "joe", "clean", row["speech_seed"])
    heard = [s for p, _, s, _ in seen if p == "spy-speech"]
    assert len(heard) == n + 1 and all(np.array_equal(s, whole) for s in heard)
    texts = [(i, s, k) for p, i, s, k in seen if p == "spy-text"]
    assert all(i == row["instruction"] and s is None and k == 0 for i, s, k in texts)


def test_segmented_clips_only_as_the_named_oracle_option(spies, tmp_path):
    from s2g_bench.policies.teacher_policies import sub_command

    names, seen, spoken = spies
    suite = parse_suite(_suite(names, order="strict", speech_segments="oracle"))
    results = evaluate_suite(suite, tmp_path / "out", workers=1, progress=False)
    (row,) = [r for r in results["per_episode"] if r["policy"] == "spy-speech"]
    assert row["order"] == "strict" and row["steps"] == 1  # strict: the first miss ends it
    assert _episodes(spoken) == [sub_command(row["instruction"], 0)]  # "grasp the bear" alone


def test_suite_options_are_checked():
    base = _suite(["gt-oracle"])
    for key, value, match in (
        ("order", "sorted", "execution.order"),
        ("speech_segments", "split", "execution.speech_segments"),
        ("num_targets", [1, 2], "num_targets"),
    ):
        bad = {**base, "execution": {**base["execution"], key: value}}
        with pytest.raises(ConfigError, match=match):
            parse_suite(bad)
    tasks = {**base, "conditions": [{"voice": "joe", "task": "both"}]}
    with pytest.raises(UnknownObjectError, match="unknown task"):
        parse_suite(tasks)
    detection = {
        **base,
        "conditions": [{"voice": "joe", "task": "multi"}],
        "detection": {"items": 2},
    }
    with pytest.raises(ConfigError, match="run execution only"):
        parse_suite(detection)


def test_humanoid_suite_is_the_real_robot_table():
    suite = load_suite("humanoid")
    ex = suite.execution
    assert ex.object_splits == ("unseen",) and ex.num_targets == (2, 2)
    assert ex.order == "any" and ex.speech_segments == "whole" and suite.detection.items == 0
    from s2g_bench.speech.voices import list_voices

    voices = list(dict.fromkeys(c.voice for c in suite.conditions))
    assert len(voices) == 2 and set(voices) <= set(list_voices("unseen"))
    assert {c.task for c in suite.conditions} == {"single", "multi"}
    assert len(suite.conditions) == 4 and all(c.acoustic != "clean" for c in suite.conditions)
    assert set(suite.policies) == {
        "speech2grasp",
        "speech2grasp-nodwt",
        "speech2grasp-voices",  # the student that reads two-name commands
        "whisper-cascade",
        "whisper-fast-cascade",
        "pocketsphinx-cascade",
        "text-oracle",
        "gt-oracle",
    }
    n = ex.episodes * suite.reruns  # per cell; the 95% interval at p = 0.5 within ~3 points
    assert suite.reruns >= 3 and 1.96 * (0.25 / n) ** 0.5 <= 0.031
    assert "whisper-fast-cascade" not in load_suite("quick").policies
    for name in ("paper", "multi-object"):
        assert "whisper-fast-cascade" in load_suite(name).policies


def test_tasks_make_table_v(tmp_path):
    """gt-oracle on one unseen episode of each task: Table V and both rules in the report."""
    suite = parse_suite(
        {
            "name": "tiny-humanoid",
            "reruns": 1,
            "policies": ["gt-oracle"],
            "grid": {
                "voices": ["joe_deep"],
                "acoustic": ["stationary"],
                "task": ["single", "multi"],
            },
            "detection": {"items": 0},
            "execution": {
                "episodes": 1,
                "resolution": 96,
                "object_splits": ["unseen"],
                "num_targets": 2,
            },
        }
    )
    assert [c.name for c in suite.conditions] == [
        "joe_deep/stationary/none/single",
        "joe_deep/stationary/none/multi",
    ]
    results = evaluate_suite(suite, tmp_path, workers=1, progress=False)
    single, multi = results["per_episode"]
    assert "," not in single["target"] and "order" not in single
    assert len(multi["target"].split(",")) == 2 and multi["order"] == "any"
    assert multi["success"] == (multi["steps_succeeded"] == 2)
    report = (tmp_path / "report.md").read_text()
    assert "## Multi-object: any order and spoken order" in report
    table = report.split("## Table V")[1].split("\n## ")[0]
    head = next(x for x in table.splitlines() if x.startswith("| method |"))
    assert "#1 joe_deep (stationary): single-object" in head and "#1 multi-object" in head
    (line,) = [x for x in table.splitlines() if x.startswith("| gt-oracle |")]
    assert len(line.split("|")) == len(head.split("|"))
