"""Batched inference (issue 52, part 1): ``act_batch`` against single ``act`` calls, detection
in batches against one item at a time, and the batch not leaking into an item's result.

The shipped learned policies are compared on a generated 12-sample test split with their
spoken commands: rectangles within 1e-3 px of the single-item path and identical S / U / H; an
item's batched output is bit-for-bit the same whatever else is in its batch, so detection rows
do not depend on how the items were cut into units (workers, resumed runs).
"""

from dataclasses import replace

import numpy as np
import pytest
import torch

from s2g_bench.bench.aggregate import latency_table, throughput_stats
from s2g_bench.bench.detection import run_detection
from s2g_bench.bench.runners import Unit, Worker
from s2g_bench.bench.suites import parse_suite
from s2g_bench.data.scoring import score_detections
from s2g_bench.errors import ConfigError
from s2g_bench.paths import policies_dir
from s2g_bench.policies import GraspPolicy, PolicyInput, PolicyOutput, load_policy
from s2g_bench.policies.batching import filled_chunks
from s2g_bench.policies.teacher_policies import TeacherPolicy

ITEMS = 12  # 10 seen, 2 unseen
STUDENTS = [
    n
    for n in ("speech2grasp", "speech2grasp-nodwt")
    if (policies_dir() / n / "model.safetensors").exists()
]


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    """A 12-sample test split (a few scenes with several commands each) and its spoken
    commands (training voice, clean)."""
    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.data.generate import DataConfig, generate
    from s2g_bench.speech.speak import speak_command

    root = tmp_path_factory.mktemp("batching") / "data"
    generate(root, DataConfig(samples={"train": 0, "val": 0, "test": ITEMS}), progress=False)
    ds = GraspDataset(root, "test")
    clips = [
        speak_command(s["instruction"], "joe", "clean", seed=i)[0] for i, s in enumerate(ds.samples)
    ]
    return ds, clips


def _inputs(data, noise: str | None = None) -> list[PolicyInput]:
    from s2g_bench.sim.camera_noise import noise_rng, resolve_camera_noise

    ds, clips = data
    out = []
    for i, s in enumerate(ds.samples):
        image = ds.rgb[s["scene"]]
        if noise is not None:
            image = resolve_camera_noise(noise).apply(
                image, noise_rng(int(ds.scene_seeds[s["scene"]]), 0)
            )
        out.append(
            PolicyInput(image, s["instruction"], clips[i], gt_rects=ds.target_rects(i), seed=i)
        )
    return out


class _FakeASR:
    """Hears each clip as the command it was made from (by length)."""

    def __init__(self, clips, texts):
        self.by_length = {len(c): t for c, t in zip(clips, texts, strict=True)}

    def transcribe(self, audio, sample_rate=16_000):
        return self.by_length[len(audio)].upper() + "."


def _policies(data) -> list[GraspPolicy]:
    ds, clips = data
    text = load_policy("text-oracle")
    assert isinstance(text, TeacherPolicy)
    cascade = TeacherPolicy(
        "fake-cascade", {}, text.teacher, _FakeASR(clips, [s["instruction"] for s in ds.samples])
    )
    return [
        text,
        cascade,
        *(load_policy(n) for n in STUDENTS),
        load_policy("gt-oracle"),
        load_policy("random"),
    ]


@pytest.mark.parametrize("noise", [None, "severe"])
def test_batched_predictions_equal_single_item_ones(data, noise):
    ds, _ = data
    torch.set_num_threads(1)
    inputs = _inputs(data, noise)
    for policy in _policies(data):
        policy.batch_size = 4
        seen = [inp.visible_to(policy.modality) for inp in inputs]
        single = [policy.act(inp) for inp in seen]
        batched = policy.act_batch(seen)
        assert len(batched) == len(seen) and all(isinstance(o, PolicyOutput) for o in batched)
        a, b = (np.stack([o.rect for o in outs]) for outs in (single, batched))
        np.testing.assert_allclose(b, a, atol=1e-3, rtol=0, err_msg=policy.name)
        sa, sb = (score_detections(r, ds)["aggregated"] for r in (a, b))
        np.testing.assert_equal(sa, sb, err_msg=policy.name)
        if policy.batches:
            assert all(o.cls_ms is None and o.grasp_ms > 0 for o in batched)
            assert [o.transcript for o in batched] == [o.transcript for o in single]


def test_an_items_batched_output_does_not_depend_on_its_batch(data):
    """The same item, batched with different neighbours, in another order, in a short last
    chunk or repeated (computed once), gives the same floats bit for bit (the networks always
    see full chunks)."""
    torch.set_num_threads(1)
    inputs = _inputs(data)
    for policy in _policies(data)[: 2 + len(STUDENTS)]:
        policy.batch_size = 4
        seen = [inp.visible_to(policy.modality) for inp in inputs]
        whole = policy.act_batch(seen)
        for order in ([5, 2, 7], list(range(ITEMS))[::-1], [3], [3, 5, 3, 3]):  # repeats too
            part = policy.act_batch([seen[i] for i in order])
            for k, i in enumerate(order):
                np.testing.assert_array_equal(part[k].rect, whole[i].rect, err_msg=policy.name)
                np.testing.assert_array_equal(part[k].maps, whole[i].maps, err_msg=policy.name)


def test_default_act_batch_calls_act_for_each_input():
    class Count(GraspPolicy):
        calls = 0

        def act(self, inp):
            Count.calls += 1
            return PolicyOutput(np.full(5, float(inp.seed)), grasp_ms=1.0)

    policy = Count("count", "none")
    image = np.zeros((224, 224, 3), np.uint8)
    outs = policy.act_batch([PolicyInput(image, seed=s) for s in range(3)])
    assert Count.calls == 3 and [o.rect[0] for o in outs] == [0.0, 1.0, 2.0]
    assert policy.to("cpu") is policy and not policy.batches
    assert policy.act_batch([]) == []


def test_filled_chunks_repeat_the_last_index():
    assert filled_chunks(5, 4) == [([0, 1, 2, 3], 4), ([4, 4, 4, 4], 1)]
    assert filled_chunks(0, 4) == []


def test_text_features_of_the_batched_path_do_not_depend_on_their_neighbours():
    from s2g_bench.models.text_encoder import TextEncoder

    torch.set_num_threads(1)
    texts = [
        "grasp the mug",
        "pick up the banana",
        "grasp the red car",
        "lift the cup",
        "grasp the pen",
    ]
    enc = TextEncoder()
    alone = {t: enc.tokens([t])[0][0] for t in texts}
    enc.tokens(texts, batched=True)
    first = {t: enc.batched_cache[t].clone() for t in texts}
    enc.batched_cache.clear()
    enc.tokens(texts[::-1][:3], batched=True)
    enc.tokens(texts, batched=True)
    for t in texts:
        torch.testing.assert_close(enc.batched_cache[t], first[t], atol=0, rtol=0)
        torch.testing.assert_close(first[t], alone[t][: len(first[t])], atol=1e-5, rtol=0)
    tokens, mask = enc.tokens(texts, batched=True)
    assert tokens.shape[0] == len(texts) and mask.sum(1).tolist() == [len(first[t]) for t in texts]
    assert set(enc.cache) == set(texts)  # the single path's cache is its own


SUITE = {
    "name": "batching",
    "seed": 1,
    "policies": ["gt-oracle", "random", "text-oracle", *STUDENTS],
    "conditions": [
        {"voice": "joe", "acoustic": "clean", "camera": "none"},
        {"voice": "joe", "acoustic": "clean", "camera": "mild"},
    ],
    "detection": {"items": ITEMS, "batch_size": 4, "latency_every": 3},
}


def _strip(rows):
    return [{k: v for k, v in r.items() if "latency" not in k} for r in rows]


@pytest.fixture(scope="module")
def worker(data, tmp_path_factory):
    ds, _ = data
    torch.set_num_threads(1)
    suite = parse_suite({**SUITE, "detection": {**SUITE["detection"], "dataset": str(ds.root)}})
    w = Worker(suite, str(ds.root), str(tmp_path_factory.mktemp("out")))
    yield w
    w.close()


def test_detection_rows_do_not_depend_on_the_units(worker):
    whole = run_detection(worker, Unit("detection", 0, tuple(range(ITEMS))))
    cut = [
        r
        for part in ((0, 1, 2), (3,), tuple(range(4, ITEMS)))
        for r in run_detection(worker, Unit("detection", 0, part))
    ]
    assert _strip(whole) == _strip(cut)
    for r in whole:
        learned = r["policy"] not in ("gt-oracle", "random")
        assert r["batched"] == (learned and r["item"] % 3 != 0)
        assert (r["latency_ms"] is None) == r["batched"]
        assert r["amortized_latency_ms"] >= 0
    stats = {r["policy"]: r for r in latency_table(whole)}
    assert (
        stats["text-oracle"]["batched_items"] == 2 * 8 and stats["text-oracle"]["items_per_s"] > 0
    )
    assert (
        stats["gt-oracle"]["batched_items"] == 0
        and stats["gt-oracle"]["batched_items_per_s"] is None
    )


def test_batched_detection_scores_as_one_item_at_a_time(worker):
    from s2g_bench.bench.aggregate import aggregate

    unit = Unit("detection", 0, tuple(range(ITEMS)))
    batched = run_detection(worker, unit)
    one = replace(worker.suite, detection=replace(worker.suite.detection, batch_size=1))
    worker.suite = one
    try:
        single = run_detection(worker, unit)
    finally:
        worker.suite = replace(one, detection=replace(one.detection, batch_size=4))
    assert not any(r["batched"] for r in single)
    for a, b in zip(single, batched, strict=True):
        assert (a["policy"], a["item"], a["condition"]) == (b["policy"], b["item"], b["condition"])
        np.testing.assert_allclose(b["rect"], a["rect"], atol=1.5e-3, rtol=0)  # 3-decimal rows
    figures = ("S", "U", "H", "success", "n_seen", "n_unseen")
    for a, b in zip(aggregate(single), aggregate(batched), strict=True):
        assert a["n_unseen"] > 0
        assert {k: a[k] for k in figures} == {k: b[k] for k in figures}


def test_throughput_stats():
    rows = [
        {"metric": "detection", "policy": "p", "batched": False, "amortized_latency_ms": 10.0},
        {"metric": "detection", "policy": "p", "batched": True, "amortized_latency_ms": 2.0},
        {"metric": "detection", "policy": "p", "batched": True, "amortized_latency_ms": 3.0},
    ]
    s = throughput_stats(rows)
    assert s == {
        "batched_items": 2,
        "items_per_s": 200.0,
        "single_items_per_s": 100.0,
        "batched_items_per_s": 400.0,
    }
    assert throughput_stats([{"latency_ms": 1.0}])["items_per_s"] is None  # an older run's rows


def test_suite_batch_options_are_checked():
    suite = parse_suite(SUITE)
    assert suite.detection.batch_size == 4 and suite.device == "cpu"
    assert suite.override(batch_size=1, device="auto").detection.batch_size == 1
    assert suite.to_json()["detection"]["latency_every"] == 3
    with pytest.raises(ConfigError, match="batch_size"):
        parse_suite({**SUITE, "detection": {"items": 2, "batch_size": 0}})
    with pytest.raises(ConfigError, match="device"):
        parse_suite({**SUITE, "device": "tpu"})
