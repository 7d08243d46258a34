"""Policies behind one interface: the registry, the reference policies and the teacher's."""

import json

import numpy as np
import pytest

from s2g_bench.errors import ConfigError, S2GError, UnknownObjectError
from s2g_bench.grasp.metrics import grasp_success
from s2g_bench.policies import (
    GraspPolicy,
    PolicyInput,
    PolicyOutput,
    known_policies,
    load_policy,
    read_card,
    registry,
)
from s2g_bench.policies.teacher_policies import TeacherPolicy, sub_command
from tests.golden.make_student_golden import STUDENTS

SHIPPED = ("text-oracle", "whisper-cascade", "pocketsphinx-cascade", "gt-oracle", "random")
ISSUE_NAMES = (*SHIPPED, "speech2grasp", "speech2grasp-nodwt")


def _image(size=224):
    return np.random.default_rng(0).integers(0, 255, (size, size, 3), dtype=np.uint8)


def test_registry_knows_every_issue_name():
    assert set(ISSUE_NAMES) <= set(known_policies())


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_cards_are_complete(name):
    card = read_card(name)
    assert card["name"] == name and card["kind"] and card["description"]
    assert card["modality"] in ("text", "speech", "oracle", "none")
    if card["kind"] in ("cascade", "text-oracle"):
        assert card["detector"] == "teacher"  # by name: no weight copies
    assert not list((registry.policies_dir() / name).glob("*.safetensors"))


def test_unknown_policy_lists_the_known_ones():
    with pytest.raises(UnknownObjectError, match="known: .*gt-oracle"):
        load_policy("no-such-policy")


def test_unshipped_policy_fails_clearly(tmp_path, monkeypatch):
    monkeypatch.setattr(registry, "policies_dir", lambda: tmp_path)
    with pytest.raises(UnknownObjectError, match="unknown policy 'speech2grasp'"):
        load_policy("speech2grasp")
    # A card whose code is missing is also "not available", not an ImportError.
    (tmp_path / "mine").mkdir()
    card = {"kind": "x", "loader": "s2g_bench.policies.not_written_yet:load"}
    (tmp_path / "mine" / "card.json").write_text(json.dumps(card))
    assert "mine" in known_policies()
    with pytest.raises(S2GError, match="not installed"):
        load_policy("mine")


def test_gt_oracle_grasps_the_ground_truth():
    policy = load_policy("gt-oracle")
    assert isinstance(policy, GraspPolicy) and policy.modality == "oracle"
    gts = np.array([[50, 60, 0.3, 20, 10], [120, 100, -0.5, 30, 15]], np.float32)
    out = policy.act(PolicyInput(_image(), gt_rects=gts, gt_parts=("handle", "body")))
    assert grasp_success(out.rect, gts) and out.cls_ms is None and out.grasp_ms >= 0
    out = policy.act(
        PolicyInput(_image(), gt_rects=gts, gt_parts=("handle", "body"), target_part="body")
    )
    np.testing.assert_allclose(out.rect, gts[1])


@pytest.mark.parametrize("size", [224, 96])
def test_random_is_seeded_and_inside_the_image(size):
    policy = load_policy("random")
    rects = np.stack([policy.act(PolicyInput(_image(size), seed=s)).rect for s in range(200)])
    assert np.all(rects[:, 0] >= 0) and np.all(rects[:, 0] <= size - 1)
    assert np.all(rects[:, 1] >= 0) and np.all(rects[:, 1] <= size - 1)
    assert np.all(np.abs(rects[:, 2]) <= np.pi / 2) and np.all(rects[:, 3] > 0)
    again = policy.act(PolicyInput(_image(size), seed=7)).rect
    np.testing.assert_array_equal(again, rects[7])
    assert not np.array_equal(rects[7], rects[8])


def test_output_checks_its_rectangle():
    with pytest.raises(ConfigError, match="5 values"):
        PolicyOutput(np.zeros(4))


@pytest.mark.parametrize(
    "text, step, expected",
    [
        ("grasp the mug by its handle", 0, "grasp the mug by its handle"),
        ("Grasp the mug.", 0, "grasp the mug"),
        ("grasp the bear then the bottle", 0, "grasp the bear"),
        ("grasp the bear then the bottle", 1, "grasp the bottle"),
        ("pick up the t-shirt and then the cup and then the pen", 2, "grasp the pen"),
        ("first grab the bear and after that the cup", 1, "grasp the cup"),
        ("grasp the bear then the bottle", 2, "grasp the bottle"),  # a dropped connector
        ("grasp the bear", 1, "grasp the bear"),
    ],
)
def test_sub_command(text, step, expected):
    assert sub_command(text, step) == expected


class _FakeASR:
    def __init__(self, text):
        self.text, self.calls = text, 0

    def transcribe(self, audio, sample_rate=16_000):
        self.calls += 1
        return self.text


def test_text_oracle_and_a_cascade_share_the_interface():
    text_oracle = load_policy("text-oracle")
    assert text_oracle.modality == "text"
    inp = PolicyInput(_image(), "grasp the mug by its handle")
    out = text_oracle.act(inp)
    assert out.rect.shape == (5,) and out.maps.shape == (4, 80, 112)
    assert out.transcript is None and 0 < out.cls_ms <= out.grasp_ms
    with pytest.raises(ConfigError, match="224x224"):
        text_oracle.act(PolicyInput(_image(96), "grasp the mug"))

    # The same teacher behind a (fake) ASR that hears the true text: the same grasp.
    asr = _FakeASR("Grasp the mug by its handle.")
    cascade = TeacherPolicy("fake-cascade", {}, text_oracle.teacher, asr)
    wave = np.random.default_rng(1).normal(0, 0.1, 16000).astype(np.float32)
    heard = cascade.act(PolicyInput(_image(), "ignored", wave))
    assert cascade.modality == "speech" and heard.transcript == asr.text
    np.testing.assert_allclose(heard.rect, out.rect)
    cascade.act(PolicyInput(_image(), "ignored", wave, step=0))
    assert asr.calls == 1  # the same clip is transcribed once
    with pytest.raises(ConfigError, match="speech"):
        cascade.act(PolicyInput(_image(), "no speech"))


@pytest.mark.parametrize("name", STUDENTS)
def test_shipped_student_cards_are_complete(name):
    card = read_card(name)
    assert card["kind"] == "student" and card["modality"] == "speech"
    assert card["speech_samples"] == card["train"]["speech_samples"] > 0
    assert card["teacher"] == "teacher" and card["test_metrics"]["none"]["cos_mean"] > 0.9


@pytest.mark.parametrize("name", STUDENTS[:2])
def test_students_grasp_from_speech(name):
    from s2g_bench.speech.speak import speak_command

    policy = load_policy(name)
    assert policy.modality == "speech"
    wave, _ = speak_command("grasp the mug by its handle", "joe", "clean", seed=0)
    out = policy.act(PolicyInput(_image(), "ignored", wave))
    assert out.rect.shape == (5,) and out.maps.shape == (4, 80, 112)
    assert out.transcript is None and 0 < out.cls_ms <= out.grasp_ms
    np.testing.assert_array_equal(policy.act(PolicyInput(_image(), "x", wave)).rect, out.rect)
    with pytest.raises(ConfigError, match="speech"):
        policy.act(PolicyInput(_image(), "no speech"))


def test_each_modality_sees_only_its_inputs():
    wave = np.zeros(160, np.float32)
    gts = np.array([[50, 60, 0.3, 20, 10]], np.float32)
    full = PolicyInput(_image(), "grasp the mug", wave, 8000, gts, ("handle",), "handle", 1, 7)
    assert full.visible_to("oracle") is full
    for modality in ("text", "speech", "none"):
        seen = full.visible_to(modality)
        assert seen.image is full.image and (seen.step, seen.seed, seen.sample_rate) == (1, 7, 8000)
        assert seen.instruction == ("grasp the mug" if modality == "text" else "")
        assert (seen.speech is wave) == (modality == "speech")
        assert seen.gt_rects.shape == (0, 5) and seen.gt_parts == () and seen.target_part == ""
    with pytest.raises(ConfigError, match="modality"):
        full.visible_to("vision")
