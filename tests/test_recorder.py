"""Rerun recordings of episodes load and verify headlessly."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import s2g_bench
from s2g_bench.viz.record import record_oracle_episodes


def _rerun_cli() -> str:
    exe = Path(sys.executable).with_name("rerun")
    return str(exe) if exe.exists() else (shutil.which("rerun") or "rerun")


@pytest.mark.parametrize("env_id", s2g_bench.ALL_ENVS)
def test_recording_verifies(env_id, tmp_path):
    paths = record_oracle_episodes(env_id, 1, 3, tmp_path, resolution=96)
    assert len(paths) == 1 and paths[0].stat().st_size > 10_000
    result = subprocess.run(
        [_rerun_cli(), "rrd", "verify", str(paths[0])], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stdout + result.stderr
    listing = subprocess.run(
        [_rerun_cli(), "rrd", "print", str(paths[0])], capture_output=True, text=True, timeout=120
    ).stdout
    for entity in (
        "camera/rgb",
        "camera/depth",
        "camera/grasp/ground_truth",
        "camera/grasp/executed",
        "command",
        "outcome",
        "world/",
    ):
        assert entity in listing, f"{entity} missing from the recording"
