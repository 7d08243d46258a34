"""The command line: the oracle job and recordings run end to end; bad arguments and paths
stop with one line and exit 2."""

import os
import re

import pytest

from s2g_bench.cli import main


def test_oracle_command_prints_success_rate(capsys):
    assert main(["oracle", "--episodes", "2", "--resolution", "96", "--split", "unseen"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"S2G-SingleObject-v0 \[unseen\] oracle success \d/2 = [01]\.\d{3}", out)


def test_record_command_writes_rrd(tmp_path, capsys):
    assert main(["record", "--episodes", "1", "--out", str(tmp_path)]) == 0
    assert list(tmp_path.glob("episode_*.rrd"))


@pytest.fixture
def a_file(tmp_path):
    path = tmp_path / "a_file"
    path.write_text("x")
    return path


@pytest.mark.parametrize(
    "argv, flag, says",
    [
        (["say", "hi", "--seed", "-1", "--out", "{tmp}/a.wav"], "--seed", "integer in 0.."),
        (["say", "hi", "--out", "{tmp}/a.mp3"], "--out", "must end in .wav, .flac, .ogg"),
        (["say", "x" * 2000, "--out", "{tmp}/a.wav"], "text", "1-300 characters, got 2000"),
        (["say", "hi", "--out", "{file}/a.wav"], "--out", "is a file, not a folder"),
        (["record", "--env", "Nope-v0"], "--env", "unknown env 'Nope-v0'"),
        (["oracle", "--env", "Nope-v0"], "--env", "choose one of S2G-SingleObject-v0"),
        (["oracle", "--episodes", "-1"], "--episodes", "integer >= 1, got '-1'"),
        (["record", "--out", "{file}"], "--out", "is a file, not a folder"),
        (["generate", "--size", "0", "--out", "{tmp}/d"], "--size", "integer >= 1, got '0'"),
        (["generate", "--out", "{file}/sub"], "--out", "lies under"),
        (["train-teacher", "--batch-size", "0"], "--batch-size", "integer >= 1"),
        (["train-teacher", "--lr", "nan"], "--lr", "finite number, got 'nan'"),
        (["train-teacher", "--lr=-0.001"], "--lr", "> 0"),
        (["train-student", "--epochs", "many"], "--epochs", "got 'many'"),
        (["evaluate", "--out", "{file}"], "--out", "is a file, not a folder"),
        (["evaluate", "--episodes", "-1"], "--episodes", "integer >= 0"),
        (["evaluate", "--items", "-3"], "--items", "integer >= 0, got '-3'"),
        (["eval-teacher", "--out", "{tmp}"], "--out", "is a folder, not a file"),
        (["transcribe", "{tmp}/missing.wav"], "file", "not found"),
    ],
)
def test_bad_arguments_stop_in_the_parser_with_one_line(argv, flag, says, tmp_path, a_file, capsys):
    argv = [a.format(tmp=tmp_path, file=a_file) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert f"error: argument {flag}: " in err and says in err, err


def test_evaluate_checks_its_output_folder_before_the_suite_runs(tmp_path, monkeypatch, capsys):
    import s2g_bench.bench.evaluate as evaluate

    def never(*args, **kwargs):
        raise AssertionError("the suite ran")

    monkeypatch.setattr(evaluate, "evaluate_suite", never)
    out = tmp_path / "out"
    (out / "results.json").mkdir(parents=True)  # results.json could not be written
    assert main(["evaluate", "--suite", "quick", "--out", str(out)]) == 2
    assert "results.json is a folder" in capsys.readouterr().err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_output_folder_is_refused(tmp_path, capsys):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        assert main(["record", "--out", str(folder / "rec")]) == 2
        assert "is not writable" in capsys.readouterr().err
    finally:
        folder.chmod(0o700)


def test_path_errors_are_one_line_and_bugs_keep_their_traceback(monkeypatch, tmp_path, capsys):
    import s2g_bench.viz.record as record

    def denied(*args, **kwargs):
        raise PermissionError(13, "Permission denied", str(tmp_path / "episode_0.rrd"))

    monkeypatch.setattr(record, "record_oracle_episodes", denied)
    assert main(["record", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err == f"s2g-bench record: error: {tmp_path / 'episode_0.rrd'}: Permission denied\n"

    def bug(*args, **kwargs):
        raise OSError("a socket broke")  # no file name: not the user's path

    monkeypatch.setattr(record, "record_oracle_episodes", bug)
    with pytest.raises(OSError, match="socket"):
        main(["record", "--out", str(tmp_path)])


def test_help_returns_zero(capsys):
    assert main(["say", "--help"]) == 0
    assert "at most 300 characters" in capsys.readouterr().out
