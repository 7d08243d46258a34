"""The voice bank: sets, determinism bit for bit, user voices."""

import hashlib
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from s2g_bench.errors import AudioError, ConfigError, UnknownObjectError
from s2g_bench.speech import tts_espeak, voices
from s2g_bench.speech.audio import save_wav
from s2g_bench.speech.speak import SpeechSampler, pad_to, speak_command
from s2g_bench.speech.tts_espeak import EspeakParams
from s2g_bench.speech.tts_piper import PiperParams, get_engine
from s2g_bench.speech.user_voices import (
    add_command_voice,
    add_folder_voice,
    folder_texts,
    load_voice_file,
)

TEXT = "grasp the mug by its handle"


def test_voice_sets():
    assert voices.resolve_voices("training") == ("joe",)
    unseen = voices.resolve_voices("unseen")
    assert len(unseen) >= 7 and "joe" not in unseen
    assert sum(voices.get_voice(v).engine == "piper" for v in unseen) >= 3
    assert sum(voices.get_voice(v).engine == "espeak" for v in unseen) >= 3
    assert set(voices.resolve_voices("all")) >= {"joe", *unseen}
    assert voices.resolve_voices(["joe_deep", "joe"]) == ("joe_deep", "joe")
    assert voices.resolve_voices("espeak_us_m3") == ("espeak_us_m3",)
    with pytest.raises(UnknownObjectError, match="nobody"):
        voices.resolve_voices(["joe", "nobody"])
    with pytest.raises(ConfigError):
        voices.resolve_voices([])


def test_piper_is_reproducible_from_its_seed_alone():
    engine = get_engine()
    a = engine.synthesize(TEXT, PiperParams(), seed=5)
    engine.synthesize("something else first", PiperParams(), seed=1)  # advances no hidden state
    b = engine.synthesize(TEXT, PiperParams(), seed=5)
    c = engine.synthesize(TEXT, PiperParams(), seed=6)
    assert a.dtype == np.float32 and np.array_equal(a, b)
    assert not np.array_equal(a[: len(c)], c[: len(a)])  # the seed matters
    assert 1.0 < len(a) / engine.sample_rate < 3.5


def test_espeak_is_reproducible_across_calls():
    p = EspeakParams(voice="en-us+m3", rate=150)
    a, b = tts_espeak.synthesize(TEXT, p), tts_espeak.synthesize(TEXT, p)
    assert np.array_equal(a, b) and len(a) > tts_espeak.SAMPLE_RATE
    with pytest.raises(Exception, match="voice"):
        tts_espeak.synthesize(TEXT, EspeakParams(voice="xx-nowhere"))


def test_every_builtin_voice_speaks_16k():
    for name in voices.list_voices():
        if voices.get_voice(name).split == "user":
            continue
        x = voices.synthesize("pick up the banana", name, seed=0)
        assert x.dtype == np.float32 and x.ndim == 1
        assert 0.5 < len(x) / 16000 < 4.0, name
        assert abs(float(np.max(np.abs(x))) - voices.LEVEL) < 1e-6


def _digest(x: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(x, dtype=np.float32).tobytes()).hexdigest()


@pytest.mark.parametrize("voice", ["joe", "joe_bright", "espeak_gb_f2"])
def test_speak_command_is_bit_for_bit_across_processes(voice, tmp_path):
    """Same text, voice, condition, seed: the same samples, in a fresh process with an empty cache."""
    wave, rate = speak_command(TEXT, voice, "babble", seed=11)
    assert rate == 16000 and wave.dtype == np.float32
    again, _ = speak_command(TEXT, voice, "babble", seed=11)
    assert np.array_equal(wave, again)
    code = (
        "import hashlib, numpy as np; from s2g_bench.speech.speak import speak_command; "
        f"w, _ = speak_command({TEXT!r}, {voice!r}, 'babble', 11); "
        "print(hashlib.sha256(np.ascontiguousarray(w, dtype=np.float32).tobytes()).hexdigest())"
    )
    env = {**os.environ, "S2G_CACHE": str(tmp_path)}
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == _digest(wave)
    other, _ = speak_command(TEXT, voice, "babble", seed=12)
    assert _digest(other) != _digest(wave)


def test_sampler_and_padding():
    sampler = SpeechSampler("unseen", "all")
    assert sampler.draw(3) == sampler.draw(3)
    drawn = {sampler.draw(s) for s in range(60)}
    assert len({v for v, _ in drawn}) > 4 and len({c for _, c in drawn}) == 5
    padded, n = pad_to(np.ones(10, np.float32), 16)
    assert n == 10 and padded.shape == (16,) and padded[10:].sum() == 0
    with pytest.raises(AudioError):
        pad_to(np.ones(20, np.float32), 16)


def test_command_voice(tmp_path):
    script = tmp_path / "tts.py"
    script.write_text(
        "import sys, numpy as np, soundfile as sf\n"
        "text, out = sys.argv[1], sys.argv[2]\n"
        "t = np.arange(int(0.1 * len(text) * 8000)) / 8000\n"
        "sf.write(out, 0.3 * np.sin(2 * np.pi * 300 * t), 8000)\n"
    )
    voice = add_command_voice(
        "test_cmd", f"{sys.executable} {script} {{text}} {{out}}", replace=True
    )
    x = voices.synthesize("pick up the mug; rm -rf /", voice.name)  # one argv item, no shell
    assert abs(len(x) - 0.1 * 25 * 16000) < 200 and voice.split == "user"
    assert "test_cmd" in voices.resolve_voices("user")
    noop = tmp_path / "noop.py"
    noop.write_text("")
    bad = add_command_voice("test_bad", f"{sys.executable} {noop} {{text}} {{out}}", replace=True)
    with pytest.raises(AudioError, match="without"):
        voices.synthesize("pick up the fork", bad)
    with pytest.raises(ConfigError, match="placeholders"):
        add_command_voice("test_nope", "say {text}")


def _logging_tts(tmp_path):
    """A TTS program that writes its argv (after the script) to log.json and a tone to argv[-1]."""
    script = tmp_path / "tts.py"
    script.write_text(
        "import json, sys, numpy as np, soundfile as sf\n"
        f"open({str(tmp_path / 'log.json')!r}, 'w').write(json.dumps(sys.argv[1:]))\n"
        "sf.write(sys.argv[-1], 0.3 * np.sin(np.arange(4000) / 8.0), 8000)\n"
    )
    return script


def test_command_voice_text_reaches_the_program_as_one_argument_and_runs_nothing(tmp_path):
    """Shell payloads in the text run nothing (no marker file appears): the program gets the
    text as one argument, ``{out}`` in the text stays literal; shell templates are refused."""
    script = _logging_tts(tmp_path)
    marker = tmp_path / "marker"
    voice = add_command_voice(
        "test_log", f"{sys.executable} {script} --say {{text}} {{out}}", replace=True
    )
    payloads = [
        f"pick up the mug $(touch {marker})",
        f"pick up the mug `touch {marker}`",
        f'pick up the mug" && touch {marker} && echo "',
        f"pick up the mug; touch {marker}",
        f"pick up the mug | touch {marker}",
        "pick up the {out} and the {seed}",
    ]
    for text in payloads:
        voices.synthesize(text, voice, use_cache=False)
        argv = json.loads((tmp_path / "log.json").read_text())
        assert argv[:2] == ["--say", text] and len(argv) == 3, argv
        assert not marker.exists(), text
    with pytest.raises(ConfigError, match="option"):
        voices.synthesize("--help me", voice, use_cache=False)
    dashed = add_command_voice(
        "test_dashed", f"{sys.executable} {script} -- {{text}} {{out}}", replace=True
    )
    voices.synthesize("-v pick up the mug", dashed, use_cache=False)
    assert json.loads((tmp_path / "log.json").read_text())[:2] == ["--", "-v pick up the mug"]
    for template, what in (
        (f"sh -c '{script} \"{{text}}\" {{out}}'", "as code"),
        ("/bin/bash -lc 'tts {text} {out}'", "as code"),
        ("cmd.exe /c tts {text} {out}", "as code"),
        ("env sh -c 'tts {text} {out}'", "as code"),
        (f"{sys.executable} -c 'print(\"{{text}}\")' {{out}}", "as code"),
        ("tts {text} > {out}", "shell syntax"),
        ("{text} {out}", "placeholder"),
        ("tts '{text} {out}", "quotation"),
    ):
        with pytest.raises(ConfigError, match=what):
            add_command_voice("test_shell", template, replace=True)
    assert not marker.exists()


def test_a_missing_user_voice_file_fails_only_user_voices(tmp_path, monkeypatch, capsys):
    from s2g_bench.cli import main

    missing = tmp_path / "nowhere" / "voices.json"
    monkeypatch.setenv("S2G_USER_VOICES", str(missing))
    assert voices.get_voice("joe").name == "joe"
    assert main(["say", "pick up the mug", "--voice", "joe", "--out", str(tmp_path / "a.wav")]) == 0
    with pytest.raises(ConfigError, match="S2G_USER_VOICES"):
        voices.get_voice("my_own")
    with pytest.raises(ConfigError, match=str(missing)):
        voices.resolve_voices("user")
    capsys.readouterr()
    assert main(["say", "--list"]) == 0
    out = capsys.readouterr()
    assert "joe" in out.out and "S2G_USER_VOICES" in out.err
    assert main(["say", "hi", "--voice", "my_own", "--out", str(tmp_path / "b.wav")]) == 2
    assert "S2G_USER_VOICES" in capsys.readouterr().err


def test_corrupt_speech_cache_entries_are_made_again(tmp_path):
    """A cached clip replaced by zeros, flipped or cut short is remade (same samples), with a
    warning naming it; an entry from before digests with real numbers is kept."""
    from s2g_bench.speech.cache import ArrayCache

    voice = voices.get_voice("espeak_us_m3")
    first = voices.synthesize(TEXT, voice, seed=0)
    cache = voices._cache()
    path = cache.path(voices._key(voice, TEXT, 0))
    assert path.exists() and path.with_suffix(".sha256").exists()
    good = path.read_bytes()
    for bad in (
        lambda: np.save(path, np.zeros_like(first)),
        lambda: path.write_bytes(good[:-50]),
        lambda: path.write_bytes(good[:200] + bytes([good[200] ^ 1]) + good[201:]),
    ):
        bad()
        with pytest.warns(UserWarning, match=str(path)):
            again = voices.synthesize(TEXT, voice, seed=0)
        assert np.array_equal(again, first) and path.read_bytes() == good
    legacy = ArrayCache("legacy", root=tmp_path)
    legacy.put("ab" * 32, first)
    legacy.path("ab" * 32).with_suffix(".sha256").unlink()  # written before digests were kept
    assert np.array_equal(legacy.get("ab" * 32), first)
    assert legacy.path("ab" * 32).with_suffix(".sha256").exists()  # adopted
    legacy.put("cd" * 32, np.zeros(100, np.float32))
    legacy.path("cd" * 32).with_suffix(".sha256").unlink()
    with pytest.warns(UserWarning, match="no usable numbers"):
        assert legacy.get("cd" * 32) is None


def test_folder_voice_and_voice_file(tmp_path):
    rec = tmp_path / "rec"
    rec.mkdir()
    x = (0.4 * np.sin(np.arange(24000) / 24000 * 2 * np.pi * 200)).astype(np.float32)
    save_wav(rec / "Grasp_the_mug_by_its_handle.wav", np.stack([x, x], 1), 24000)  # stereo, 24 kHz
    assert folder_texts(rec) == [TEXT]
    add_folder_voice("test_rec", rec, replace=True)
    wave, rate = speak_command("grasp the mug by its handle!", "test_rec", "clean")
    assert rate == 16000 and abs(len(wave) - 16000) <= 1
    with pytest.raises(AudioError, match="no recording"):
        speak_command("pick up the banana", "test_rec")
    (tmp_path / "voices.json").write_text(
        json.dumps({"voices": [{"name": "test_file", "folder": "rec"}]})
    )
    assert [v.name for v in load_voice_file(tmp_path / "voices.json")] == ["test_file"]
    with pytest.raises(ConfigError):
        add_folder_voice("test_empty", tmp_path / "missing")


# The shipped voices' cache keys (content hashes) as they were before the voice bank grew
# (issue 55): an unchanged key reads the same cached waveform, and an unchanged recipe for the
# key (engine, model and size, settings, text, seed) makes the same one bit for bit.
SHIPPED_KEYS = {
    "joe": "1f449333bb308adb016bd34a514c4d0d372d1d9a1838a33ae3c9f7f2f429db85",
    "joe_bright": "5cdbe88b416e8d3387af4d68c39b656f086e70618e4f7726a54efc3de6e9b0b3",
    "joe_deep": "d15bd197d1dcafabb5d9c45d58a9199caecd6ef35af2bcaf4d382ee0098f36be",
    "joe_fast": "5fd9e710d801acbea5066605c5bec6a2e48e52bf6cf94985cbb442077ea5d28d",
    "joe_slow": "498c363103ba9a3f8dc70cd53aba61b2e96ea8e8cf8873b150dfa79e0397555e",
    "espeak_us_m3": "023a633c6d0058bb9a229fa34b1e5688f024ba76b02c814a05b219665c71b76a",
    "espeak_gb_f2": "831f213595951445bb13407ff48ae94f5271742e28612fa62b752d4035d1ab2d",
    "espeak_us_klatt": "244aa46e82392b8bfc25a2df9d6593540b78e09020b6c78940af01a4da9b780a",
    "espeak_sc_m7": "e3a7c379f4fdc5d6eda0c433e75083620f73518cf9c9b9aa85751d19efed8621",
}


def test_the_shipped_voices_keep_their_cache_keys_and_sets():
    for name, key in SHIPPED_KEYS.items():
        assert voices._key(voices.get_voice(name), TEXT, 11) == key, name
    assert set(SHIPPED_KEYS) <= {
        *voices.resolve_voices("training"),
        *voices.resolve_voices("unseen"),
    }
