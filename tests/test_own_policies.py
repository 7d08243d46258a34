"""Policies from outside ``policies/``: ``evaluate --policy-dir``, entry points, name clashes,
and the run recording of success rates that ``evaluate --record`` writes beside the episodes'.

The evaluation here runs a policy written into ``tmp_path`` beside the two model-free shipped
ones, in two spawned workers, on 4 detection items and 1 episode per split at 96x96.
"""

import importlib.metadata
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from s2g_bench.bench.aggregate import FIGURES
from s2g_bench.bench.run_recording import TIMELINE, entity_path
from s2g_bench.cli import main
from s2g_bench.errors import ConfigError, S2GError
from s2g_bench.paths import project_root
from s2g_bench.policies import PolicyInput, known_policies, load_policy, registry
from s2g_bench.policies.registry import ENTRY_POINT_GROUP, PolicyNameClashError

TINY = """
name = "tiny-own"
seed = 5
reruns = 2
policies = ["gt-oracle", "random"]
conditions = [{ voice = "joe", acoustic = "clean", camera = "none" }]
[detection]
items = 4
[execution]
episodes = 1
resolution = 96
"""

POLICY = """
import time

import numpy as np

from s2g_bench.policies.base import GraspPolicy, PolicyInput, PolicyOutput, elapsed_ms


class CenterPolicy(GraspPolicy):
    def act(self, inp: PolicyInput) -> PolicyOutput:
        start = time.perf_counter()
        if inp.instruction or inp.speech is not None or len(inp.gt_rects):
            raise RuntimeError("a 'none' policy was handed more than the image")
        h, w = inp.image.shape[:2]
        rect = np.array([w / 2, h / 2, 0.0, w / 8, w / 16], np.float32)
        return PolicyOutput(rect, grasp_ms=elapsed_ms(start))


def load(name, folder, card):
    return CenterPolicy(name, "none", card)
"""


def _write_policy(folder: Path, module: str = "s2g_test_center_policy") -> Path:
    folder.mkdir(parents=True)
    (folder / f"{module}.py").write_text(POLICY)
    card = {
        "name": folder.name,
        "kind": "baseline",
        "modality": "none",
        "description": "A rectangle at the image centre.",
        "loader": f"{module}:load",
    }
    (folder / "card.json").write_text(json.dumps(card))
    return folder


def _rerun_cli() -> str:
    return str(Path(sys.executable).with_name("rerun"))


def _final_scalars(path: Path) -> dict[str, tuple[int, float]]:
    """Entity path -> (last ``trial``, last value) of every scalar series in a recording."""
    from rerun.chunk import RrdReader

    last: dict[str, tuple[int, float]] = {}
    for chunk in RrdReader(path).stream():
        batch = chunk.to_record_batch()
        if chunk.is_static or "Scalars:scalars" not in batch.schema.names:
            continue
        for n, value in zip(
            batch.column(TIMELINE).to_pylist(),
            batch.column("Scalars:scalars").to_pylist(),
            strict=True,
        ):
            entity = chunk.entity_path.lstrip("/")
            if entity not in last or n > last[entity][0]:
                last[entity] = (n, value[0])
    return last


@pytest.fixture(scope="module")
def own_run(tmp_path_factory):
    """``s2g-bench evaluate`` on the tiny suite with ``--policy-dir``, ``--record 1``."""
    root = tmp_path_factory.mktemp("own")
    folder = _write_policy(root / "center-policy")
    (root / "tiny.toml").write_text(TINY)
    out = root / "out"
    argv = ["evaluate", "--suite", str(root / "tiny.toml"), "--policy-dir", str(folder)]
    try:
        rc = main([*argv, "--workers", "2", "--record", "1", "--out", str(out), "--quiet"])
    finally:
        registry.remove_policy_dir("center-policy")
    assert rc == 0
    return out, json.loads((out / "results.json").read_text())


def test_a_policy_dir_runs_beside_the_shipped_ones(own_run):
    out, results = own_run
    assert results["suite"]["policies"] == ["gt-oracle", "random", "center-policy"]
    source = results["policies"]["center-policy"]["source"]
    assert source.startswith("folder ") and source.endswith("center-policy")
    assert results["policies"]["random"]["source"] == "shipped"
    rows = [r for r in results["per_episode"] if r["policy"] == "center-policy"]
    assert len(rows) == 2 * (4 + 2)  # re-runs x (items + episodes), run in the workers
    assert all(r["latency_ms"] is not None for r in rows)
    agg = {(r["metric"], r["policy"]) for r in results["aggregated"]}
    assert {("detection", "center-policy"), ("execution", "center-policy")} <= agg
    assert {r["policy"] for r in results["latency"]} == {"gt-oracle", "random", "center-policy"}
    report = (out / "report.md").read_text()
    assert report.count("center-policy") >= 4  # both metrics' tables, every figure, latency
    assert (out / "recordings" / "center-policy" / "joe_clean_none" / "episode_0000.rrd").exists()


def test_the_run_recording_holds_the_aggregated_rates(own_run):
    out, results = own_run
    path = out / "run.rrd"
    verify = subprocess.run(
        [_rerun_cli(), "rrd", "verify", str(path)], capture_output=True, text=True, timeout=120
    )
    assert verify.returncode == 0, verify.stdout + verify.stderr
    last = _final_scalars(path)
    checked = 0
    for row in results["aggregated"]:
        cond = {k: row[k] for k in ("voice", "acoustic", "camera")}
        n = sum(
            r["metric"] == row["metric"]
            and r["policy"] == row["policy"]
            and r["condition"] == row["condition"]
            for r in results["per_episode"]
        )
        for figure in FIGURES:
            entity = entity_path(row["metric"], figure, cond, row["policy"])
            if row.get(figure) is None:  # undefined (U without unseen items) or not a figure
                assert entity not in last
                continue
            assert last[entity] == (n, row[figure]), entity
            checked += 1
    assert checked >= 3 * (2 + 5)  # policies x (detection S, success; execution's five)
    assert all(0.0 <= v <= 1.0 and math.isfinite(v) for _, v in last.values())


def test_a_policy_dir_is_checked(tmp_path, capsys):
    with pytest.raises(ConfigError, match="card.json names its loader"):
        registry.add_policy_dir(tmp_path)
    clash = _write_policy(tmp_path / "random")
    with pytest.raises(PolicyNameClashError, match="clashes with the shipped policy 'random'"):
        registry.add_policy_dir(clash)
    assert main(["evaluate", "--policy-dir", str(clash), "--items", "1", "--quiet"]) == 2
    assert "rename the folder" in capsys.readouterr().err
    # The folder's own module must be the one imported, not another of the same name.
    shadow = tmp_path / "shadowed"
    shadow.mkdir()
    (shadow / "json.py").write_text("def load(name, folder, card): ...\n")
    (shadow / "card.json").write_text(json.dumps({"loader": "json:load"}))
    name = registry.add_policy_dir(shadow)
    try:
        with pytest.raises(S2GError, match="imported from .*rename the module"):
            load_policy(name)
    finally:
        registry.remove_policy_dir(name)


def _entry_points(monkeypatch, *pairs: tuple[str, str]) -> None:
    """Makes the registry see these (name, value) entry points and no installed ones."""
    original = importlib.metadata.entry_points
    fake = [importlib.metadata.EntryPoint(n, v, ENTRY_POINT_GROUP) for n, v in pairs]
    monkeypatch.setattr(
        importlib.metadata,
        "entry_points",
        lambda **kw: fake if kw.get("group") == ENTRY_POINT_GROUP else original(**kw),
    )


def test_the_example_loads_through_its_entry_point(monkeypatch):
    """``examples/keyword-policy`` as its entry point names it: the teacher on the noun."""
    monkeypatch.syspath_prepend(str(project_root() / "examples" / "keyword-policy"))
    _entry_points(monkeypatch, ("keyword-teacher", "s2g_keyword_policy:policy_dir"))
    assert "keyword-teacher" in known_policies()
    assert registry.policy_origin("keyword-teacher") == "entry point s2g_keyword_policy:policy_dir"
    policy = load_policy("keyword-teacher")
    assert policy.modality == "text" and policy.card["name"] == "keyword-teacher"
    image = np.random.default_rng(0).integers(0, 255, (224, 224, 3), dtype=np.uint8)
    out = policy.act(PolicyInput(image, "hold the mug by its handle then the banana", step=0))
    noun = load_policy("text-oracle").act(PolicyInput(image, "grasp the mug"))
    np.testing.assert_array_equal(out.rect, noun.rect)
    assert 0 < out.cls_ms <= out.grasp_ms


def test_entry_point_clashes_are_refused(monkeypatch, tmp_path):
    _entry_points(monkeypatch, ("random", "somewhere:policy_dir"))
    with pytest.raises(PolicyNameClashError, match="clashes with the shipped policy 'random'"):
        known_policies()
    _entry_points(monkeypatch, ("mine", "pkg_a:policy_dir"), ("mine", "pkg_b:policy_dir"))
    with pytest.raises(PolicyNameClashError, match="two installed packages"):
        load_policy("mine")
    _entry_points(monkeypatch, ("absent", "s2g_no_such_package:policy_dir"))
    with pytest.raises(S2GError, match="'absent' .*does not load"):
        load_policy("absent")
