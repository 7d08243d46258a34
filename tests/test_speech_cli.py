"""``say`` and ``transcribe`` from the ``s2g-bench`` command line."""

import numpy as np
import soundfile as sf

from s2g_bench.cli import main


def test_say_then_transcribe(tmp_path, capsys):
    out = tmp_path / "mug.wav"
    assert (
        main(
            [
                "say",
                "grasp the mug by its handle",
                "--voice",
                "joe",
                "--condition",
                "clean",
                "--seed",
                "3",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    data, rate = sf.read(out)
    assert rate == 16000 and data.ndim == 1 and 1.0 < len(data) / rate < 4.0
    assert main(["transcribe", str(out), "--asr", "whisper"]) == 0
    assert "mug" in capsys.readouterr().out.lower()
    assert main(["transcribe", str(out), "--asr", "pocketsphinx"]) == 0
    assert "handle" in capsys.readouterr().out.lower()


def test_say_is_reproducible_and_lists(tmp_path, capsys):
    a, b = tmp_path / "a.wav", tmp_path / "b.wav"
    for path in (a, b):
        assert (
            main(
                [
                    "say",
                    "pick up the banana",
                    "--voice",
                    "espeak_us_m3",
                    "--condition",
                    "babble",
                    "--seed",
                    "7",
                    "--out",
                    str(path),
                ]
            )
            == 0
        )
    assert np.array_equal(sf.read(a)[0], sf.read(b)[0])
    assert main(["say", "--list"]) == 0
    listing = capsys.readouterr().out
    assert "joe" in listing and "point_source" in listing


def test_errors_are_reported_not_raised(tmp_path, capsys):
    assert main(["say", "hello", "--voice", "nobody", "--out", str(tmp_path / "x.wav")]) == 2
    assert "unknown voice 'nobody'" in capsys.readouterr().err
    silent = tmp_path / "silent.wav"
    sf.write(silent, np.zeros(16000, dtype=np.int16), 16000)
    assert main(["transcribe", str(silent)]) == 2
    assert "silent" in capsys.readouterr().err
