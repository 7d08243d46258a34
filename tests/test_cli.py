"""The command line: the oracle job and recordings run end to end."""

import re

from s2g_bench.cli import main


def test_oracle_command_prints_success_rate(capsys):
    assert main(["oracle", "--episodes", "2", "--resolution", "96", "--split", "unseen"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"S2G-SingleObject-v0 \[unseen\] oracle success \d/2 = [01]\.\d{3}", out)


def test_record_command_writes_rrd(tmp_path, capsys):
    assert main(["record", "--episodes", "1", "--out", str(tmp_path)]) == 0
    assert list(tmp_path.glob("episode_*.rrd"))
