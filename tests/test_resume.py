"""Runs that survive a kill: ``evaluate`` killed half way, run again, ends as if uninterrupted.

The run is ``s2g-bench evaluate`` on a tiny suite (gt-oracle and the test policy ``fragile``
of ``tests/fragile_policy.py``, 2 re-runs x 2 conditions x (4 items + 2 episodes) at 96x96) in
one process, 8 units. Killed by SIGKILL in its 15th policy call (the second of the second
detection unit), it leaves 5 units on disk; the same command, or ``--resume`` with another
worker count, must end with the uninterrupted run's ``results.json`` (latencies aside), and a
changed suite, card or code in that folder must be refused.
"""

import json
import os
import shutil
import signal
import subprocess
import sys

import pytest

from s2g_bench.bench import resume
from s2g_bench.bench.resume import unit_key
from s2g_bench.bench.runners import Unit
from s2g_bench.cli import main
from s2g_bench.policies import registry
from tests.fragile_policy import write_fragile
from tests.results_compare import without_latencies

CLI = "import sys; from s2g_bench.cli import main; sys.exit(main(sys.argv[1:]))"
KILLED_AFTER_UNITS = 5  # 4 execution units of 2 calls, 1 detection unit of 4, after the warm-up


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("resume")
    folder, suite = write_fragile(root, "s2g_test_fragile_resume")
    yield root, folder, suite
    registry.remove_policy_dir("fragile")


def _argv(tiny, out):
    """The command the tests run (and rerun) in ``out``, in this process."""
    _, folder, suite = tiny
    return ["evaluate", "--suite", str(suite), "--policy-dir", str(folder), "--out", str(out)]


@pytest.fixture(scope="module")
def uninterrupted(tiny):
    out = tiny[0] / "whole"
    assert main([*_argv(tiny, out), "--workers", "1", "--quiet"]) == 0
    assert not (out / "units").exists()  # a finished run keeps no units
    return json.loads((out / "results.json").read_text())


@pytest.fixture(scope="module")
def killed(tiny):
    """The folder of the same command run in a subprocess and killed half way."""
    root = tiny[0]
    out = root / "killed"
    env = {
        **os.environ,
        "S2G_TEST_KILL_AT": "15",
        "S2G_TEST_KILL_MARKER": str(root / "killed.marker"),
    }
    argv = [*_argv(tiny, out), "--workers", "1", "--quiet"]
    proc = subprocess.run(
        [sys.executable, "-c", CLI, *argv], env=env, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == -signal.SIGKILL, proc.stderr[-2000:]
    return out


def _copy(killed, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(killed, out)
    return out


def test_a_killed_run_leaves_whole_unit_files(killed):
    units = killed / "units"
    assert not (killed / "results.json").exists()
    files = sorted(p.name for p in units.iterdir())
    assert "run.json" in files and not [f for f in files if "tmp" in f]
    unit_files = [units / f for f in files if f != "run.json"]
    assert len(unit_files) == KILLED_AFTER_UNITS
    fp = json.loads((units / "run.json").read_text())
    assert fp["suite"]["name"] == "tiny-fragile" and set(fp["policies"]) == {"gt-oracle", "fragile"}
    assert len(fp["package"]["source_sha256"]) == 64
    for path in unit_files:
        unit = json.loads(path.read_text())
        per_item = 2 * 2  # conditions x policies
        assert len(unit["rows"]) == len(unit["unit"]["items"]) * per_item
        u = unit["unit"]
        assert path.stem == unit_key(Unit(u["kind"], u["rerun"], tuple(u["items"])))


def test_the_same_command_resumes_to_the_uninterrupted_results(
    tiny, killed, uninterrupted, tmp_path
):
    out = _copy(killed, tmp_path)
    assert main([*_argv(tiny, out), "--workers", "1", "--quiet"]) == 0
    results = json.loads((out / "results.json").read_text())
    assert without_latencies(results) == without_latencies(uninterrupted)
    assert f"resumed {KILLED_AFTER_UNITS} units read back" in (out / "report.md").read_text()
    assert not (out / "units").exists()


def test_resume_dir_with_two_workers(killed, uninterrupted, tmp_path, capsys):
    out = _copy(killed, tmp_path)
    assert main(["evaluate", "--resume", str(out), "--workers", "2", "--quiet"]) == 0
    results = json.loads((out / "results.json").read_text())
    assert without_latencies(results) == without_latencies(uninterrupted)
    assert f"wrote {out / 'results.json'}" in capsys.readouterr().out


@pytest.mark.parametrize("change", ["suite", "card", "code"])
def test_another_run_in_the_folder_is_refused(change, tiny, killed, tmp_path, monkeypatch, capsys):
    out = _copy(killed, tmp_path)
    argv = [*_argv(tiny, out), "--workers", "1", "--quiet"]
    card = tiny[1] / "card.json"
    original = card.read_text()
    if change == "suite":
        argv += ["--seed", "4"]
        says = "suite.seed: 3 -> 4"
    elif change == "card":
        card.write_text(json.dumps({**json.loads(original), "height_ratio": 0.25}))
        says = "policies.fragile.card.json: "
    else:
        monkeypatch.setattr(resume, "source_sha256", lambda: "0" * 64)
        says = 'package.source_sha256: "'
    try:
        assert main(argv) == 2
    finally:
        card.write_text(original)
    err = capsys.readouterr().err
    assert f"error: {out} holds an unfinished run that differs from this one (" in err, err
    assert says in err and f"delete {out / 'units'} to start over" in err, err
    assert len(list((out / "units").glob("*.json"))) == KILLED_AFTER_UNITS + 1  # left as it was
    assert not (out / "results.json").exists()


def test_resume_takes_the_suite_from_the_folder(killed, tmp_path, capsys):
    out = _copy(killed, tmp_path)
    assert main(["evaluate", "--resume", str(out), "--items", "2", "--quiet"]) == 2
    assert f"--resume {out} runs the suite the run was started with; leave out --items" in (
        capsys.readouterr().err
    )
    assert main(["evaluate", "--resume", str(tmp_path / "nothing"), "--quiet"]) == 2
    assert "holds no unfinished run to resume" in capsys.readouterr().err


def test_a_run_killed_after_its_last_unit_runs_nothing_again(
    tiny, uninterrupted, tmp_path, monkeypatch
):
    from s2g_bench.bench import evaluate

    out = tmp_path / "run"
    monkeypatch.setattr(resume.RunFolder, "close", lambda self: None)  # killed before cleanup
    assert main([*_argv(tiny, out), "--workers", "1", "--quiet"]) == 0
    (out / "results.json").unlink()
    monkeypatch.setattr(evaluate, "_run_units", lambda *a: pytest.fail("ran units again"))
    assert main([*_argv(tiny, out), "--workers", "1", "--quiet"]) == 0
    results = json.loads((out / "results.json").read_text())
    assert without_latencies(results) == without_latencies(uninterrupted)
