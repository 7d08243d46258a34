"""Suites as data and ``s2g-bench evaluate``: schema, determinism, parallel == serial, errors.

The runs here use the two model-free policies (no speech is synthesized), a few detection items
and one execution episode per object split at 96x96, so each takes seconds.
"""

import json

import pytest

from s2g_bench.bench.aggregate import aggregate
from s2g_bench.bench.evaluate import evaluate_suite, plan_units
from s2g_bench.bench.suites import list_suites, load_suite, parse_suite
from s2g_bench.cli import main
from s2g_bench.errors import ConfigError, S2GError, UnknownObjectError
from s2g_bench.policies import registry
from s2g_bench.speech.voices import resolve_voices
from tests.results_compare import without_latencies

TINY = {
    "name": "tiny",
    "seed": 3,
    "reruns": 2,
    "policies": ["gt-oracle", "random"],
    "conditions": [
        {"voice": "joe", "acoustic": "clean", "camera": "none"},
        {"voice": "joe_deep", "acoustic": "babble", "camera": "mild"},
    ],
    "detection": {"items": 4},
    "execution": {"episodes": 1, "resolution": 96},
}


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    return out, evaluate_suite(parse_suite(TINY), out, workers=1, progress=False)


def test_shipped_suites_load():
    assert {"quick", "paper", "robustness", "multi-object"} <= set(list_suites())
    quick = load_suite("quick")
    assert quick.reruns == 1 and quick.detection.items > 0 and quick.execution.episodes > 0
    assert {"speech2grasp", "speech2grasp-nodwt", "whisper-cascade"} <= set(quick.policies)
    paper = load_suite("paper")
    assert paper.reruns == 10 and {"speech2grasp-50", "speech2grasp-75"} <= set(paper.policies)
    assert [c.camera for c in paper.conditions][:3] == ["none", "mild", "severe"]  # then the -255s
    assert len(load_suite("robustness").conditions) == (1 + 8 + 5) * 5  # training, near, far
    assert load_suite("multi-object").execution.env == "S2G-MultiObject-v0"


def test_overrides_make_the_grid():
    suite = parse_suite(TINY).override(voices=["joe", "joe_fast"], acoustic=["stationary"])
    assert [c.name for c in suite.conditions] == [
        "joe/stationary/none",
        "joe/stationary/mild",
        "joe_fast/stationary/none",
        "joe_fast/stationary/mild",
    ]
    unseen = len(resolve_voices("unseen"))  # the near and far tiers' voices
    assert len(parse_suite(TINY).override(voices=["unseen"]).conditions) == unseen * 2 * 2
    suite = parse_suite(TINY).override(policies=["random"], reruns=1, items=0, seed=9)
    assert suite.policies == ("random",) and suite.reruns == 1 and suite.seed == 9


@pytest.mark.parametrize(
    "change, error, match",
    [
        ({"policies": ["nope"]}, UnknownObjectError, "unknown policy 'nope'; known: .*random"),
        ({"conditions": [{"voice": "nobody"}]}, UnknownObjectError, "unknown voice 'nobody'"),
        ({"conditions": [{"voice": "joe", "acoustic": "x"}]}, UnknownObjectError, "condition"),
        ({"conditions": [{"voice": "joe", "camera": "foggy"}]}, UnknownObjectError, "camera"),
        ({"reruns": 0}, ConfigError, "reruns"),
        ({"episodes": 3}, ConfigError, "unknown key"),
        ({"execution": {"env": "S2G-Nope-v0"}}, UnknownObjectError, "unknown env"),
    ],
)
def test_bad_suites_fail_clearly(change, error, match):
    with pytest.raises(error, match=match):
        parse_suite({**TINY, **change})


def test_override_errors_and_unknown_suite():
    with pytest.raises(UnknownObjectError, match="unknown voice"):
        parse_suite(TINY).override(voices=["nobody"])
    with pytest.raises(UnknownObjectError, match="unknown condition"):
        parse_suite(TINY).override(acoustic=["thunder"])
    with pytest.raises(UnknownObjectError, match="known: .*quick"):
        load_suite("no-such-suite")


def test_units_cover_every_item_once():
    suite = parse_suite(TINY)
    for workers in (1, 2, 5):
        units = plan_units(suite, workers, record=1)
        for kind, n in (("detection", 4), ("execution", 2)):
            for r in range(2):
                items = [i for u in units if u.kind == kind and u.rerun == r for i in u.items]
                assert sorted(items) == list(range(n))
        assert [u.record for u in units if u.record] == [(0,)]


def test_results_schema_and_report(serial_run):
    out, results = serial_run
    assert json.loads((out / "results.json").read_text()) == results
    rows = results["per_episode"]
    assert len(rows) == 2 * 2 * 2 * (4 + 2)  # reruns x conditions x policies x (items + episodes)
    for row in rows:
        for key in (
            "suite",
            "policy",
            "condition",
            "metric",
            "rerun",
            "item",
            "seed",
            "success",
            "failure_reason",
            "latency_ms",
            "cls_latency_ms",
            "category_split",
        ):
            assert key in row
    agg = results["aggregated"]
    assert len(agg) == 2 * 2 * 2  # metrics x policies x conditions
    for row in agg:
        for key in (
            "policy",
            "condition",
            "metric",
            "S",
            "U",
            "H",
            "S_std",
            "U_std",
            "H_std",
            "latency_ms_median",
            "latency_ms_p95",
            "speech_samples",
        ):
            assert key in row
    oracle = [r for r in agg if r["policy"] == "gt-oracle" and r["metric"] == "detection"]
    assert all(r["success"] == 1.0 for r in oracle)
    assert {r["policy"] for r in results["latency"]} == {"gt-oracle", "random"}
    report = (out / "report.md").read_text()
    assert "## Detection" in report and "## Execution" in report and "gt-oracle" in report
    assert (out / "latency.png").stat().st_size > 1000


def test_rerun_std_is_zero_only_when_the_reruns_agree():
    def row(rerun: int, ok: bool, split: str) -> dict:
        return {
            "suite": "s", "metric": "detection", "policy": "p", "condition": "c", "voice": "v",
            "acoustic": "clean", "camera": "none", "rerun": rerun, "success": ok,
            "category_split": split, "latency_ms": 1.0, "cls_latency_ms": None,
            "failure_reason": None if ok else "missed",
        }  # fmt: skip

    each = [(True, "seen"), (False, "seen"), (True, "unseen")]  # S 1/2, U 1, H 2/3
    rows = [row(r, ok, split) for r in range(10) for ok, split in each]
    equal = aggregate(rows)[0]  # np.std of ten equal 2/3 is 1.1e-16, not 0
    assert equal["H_std"] == 0.0 and equal["success_std"] == 0.0
    assert equal["H"] == 2 / 3 and equal["S_std"] == 0.0
    differing = aggregate([*rows, row(10, True, "seen"), row(10, True, "unseen")])[0]
    assert differing["success_std"] > 0.0 and differing["reruns"] == 11


def test_same_seed_same_results(serial_run, tmp_path):
    again = evaluate_suite(parse_suite(TINY), tmp_path, workers=1, progress=False)
    assert without_latencies(again) == without_latencies(serial_run[1])
    other = evaluate_suite(parse_suite({**TINY, "seed": 4}), tmp_path, workers=1, progress=False)
    rect = [r["rect"] for r in other["per_episode"] if r["policy"] == "random"]
    assert rect != [r["rect"] for r in serial_run[1]["per_episode"] if r["policy"] == "random"]


def test_parallel_equals_serial(serial_run, tmp_path):
    parallel = evaluate_suite(parse_suite(TINY), tmp_path, workers=2, progress=False)
    assert without_latencies(parallel) == without_latencies(serial_run[1])


def test_unavailable_policy_fails_before_any_work(tmp_path, monkeypatch):
    monkeypatch.setattr(registry, "policies_dir", lambda: tmp_path / "policies")
    with pytest.raises(S2GError, match="unknown policy .speech2grasp."):
        suite = parse_suite({**TINY, "policies": ["speech2grasp"]})
        evaluate_suite(suite, tmp_path / "out", workers=2, progress=False)
    assert not (tmp_path / "out" / "results.json").exists()


def test_cli_reports_bad_names(capsys):
    assert main(["evaluate", "--policies", "nope", "--items", "1", "--quiet"]) == 2
    assert "unknown policy 'nope'" in capsys.readouterr().err


def test_multi_object_execution_and_recordings(tmp_path):
    suite = parse_suite(
        {
            **TINY,
            "reruns": 1,
            "policies": ["gt-oracle"],
            "conditions": [{"voice": "joe"}],
            "detection": {"items": 0},
            "execution": {"env": "S2G-MultiObject-v0", "episodes": 1, "resolution": 96},
        }
    )
    results = evaluate_suite(suite, tmp_path, workers=1, record=1, progress=False)
    rows = results["per_episode"]
    assert [r["object_split"] for r in rows] == ["seen", "unseen"]
    for row in rows:
        targets = row["target"].split(",")
        assert 2 <= len(targets) <= 3 and row["steps"] == len(row["rect"]) >= 1
        assert row["success"] == (row["steps_succeeded"] == len(targets))
    assert "targets_grasped" in results["aggregated"][0]
    rrd = tmp_path / "recordings" / "gt-oracle" / "joe_clean_none" / "episode_0000.rrd"
    assert rrd.stat().st_size > 10_000
    assert not (rrd.parent / "episode_0001.rrd").exists()  # only the first episode


def test_a_policy_failing_in_a_worker_reports_its_error(tmp_path, monkeypatch):
    """The main process only checks that a loader imports; a loader that fails in the workers
    must still surface as the package's error, not as a broken process pool."""
    from s2g_bench.paths import cache_dir, project_root

    monkeypatch.setenv("S2G_CACHE", str(cache_dir()))
    (tmp_path / "assets").symlink_to(project_root() / "assets")
    (tmp_path / "policies" / "broken").mkdir(parents=True)
    card = {"kind": "x", "loader": "s2g_bench.errors:ConfigError"}  # returns no policy
    (tmp_path / "policies" / "broken" / "card.json").write_text(json.dumps(card))
    monkeypatch.setenv("S2G_ROOT", str(tmp_path))
    suite = parse_suite({**TINY, "policies": ["broken"], "execution": {"episodes": 0}})
    with pytest.raises(S2GError, match="'broken': its loader returned"):
        evaluate_suite(suite, tmp_path / "out", workers=2, progress=False)
