"""The voice bank's tiers and its engines beyond Piper and espeak-ng (Pico, Kokoro, hibari,
MBROLA): sets, tiers relative to a student's training voices, determinism, cache keys."""

import hashlib
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from s2g_bench.errors import ConfigError
from s2g_bench.speech import voices
from s2g_bench.speech.tts_kokoro import KokoroParams
from s2g_bench.speech.tts_mbrola import MbrolaParams
from s2g_bench.speech.tts_pico import PicoParams
from s2g_bench.speech.voice_bank import voice_tier

TEXT = "pick up the banana by its peel"
NEW_ENGINES = ["pico_gb", "kokoro_kumo", "hibari_heart", "mbrola_us3"]


def test_sets_and_the_unseen_selection():
    assert voices.resolve_voices("training") == ("joe",)  # the envs' default, unchanged
    near, far = voices.resolve_voices("near"), voices.resolve_voices("far")
    assert voices.resolve_voices("unseen") == near + far
    assert {"joe_bright", "joe_deep", "joe_fast", "joe_slow", "espeak_us_m3"} <= set(near)
    assert {voices.get_voice(v).engine for v in far} == {"pico", "mbrola"}
    diverse = voices.resolve_voices("diverse")
    assert len(diverse) >= 10 and not set(diverse) & {*near, *far, "joe"}
    assert voices.resolve_voices(["training", "diverse"]) == ("joe", *diverse)
    assert voices.resolve_voices(["joe_deep", "near"])[0] == "joe_deep"  # in order, no repeats
    every = voices.resolve_voices("all")
    assert set(every) >= {"joe", *diverse, *near, *far}


def test_far_engines_give_no_training_voice_of_any_recipe():
    trained = [voices.get_voice(v) for v in voices.resolve_voices(["training", "diverse"])]
    for name in voices.resolve_voices("far"):
        v = voices.get_voice(name)
        assert v.family not in {t.family for t in trained}, name
        assert voice_tier(v, trained) == "far"
    for name in voices.resolve_voices("near"):  # held out by settings only
        assert voice_tier(voices.get_voice(name), trained) == "near", name


def test_tiers_follow_what_a_student_heard():
    assert voices.tier_of("joe") == "training"
    assert voices.tier_of("joe_slow") == "near"  # joe's speaker, other settings
    assert voices.tier_of("espeak_us_m3") == "far"  # an engine joe's student never heard
    assert voices.tier_of("kokoro_alpha") == "far"
    diverse = ["training", "diverse"]
    assert voices.tier_of("kokoro_alpha", diverse) == "training"
    assert voices.tier_of("espeak_us_m3", diverse) == "near"
    assert voices.tier_of("pico_us", diverse) == "far"
    assert voices.tier_of("hibari_heart", ["kokoro_kumo"]) == "near"  # hibari is Kokoro's


def test_every_voice_records_its_licence_and_mbrola_is_never_trained_on():
    for name in voices.resolve_voices(["training", "diverse", "near", "far"]):
        assert voices.get_voice(name).licence, name
    for name in voices.resolve_voices(["training", "diverse"]):
        assert voices.get_voice(name).engine != "mbrola"
    assert "non-commercial" in voices.get_voice("mbrola_us2").licence


@pytest.mark.parametrize("name", NEW_ENGINES)
def test_new_engines_speak_and_repeat(name):
    a = voices.synthesize(TEXT, name, seed=4, use_cache=False)
    b = voices.synthesize(TEXT, name, seed=4, use_cache=False)
    assert a.dtype == np.float32 and np.array_equal(a, b)
    assert 0.8 < len(a) / 16000 < 4.0 and abs(float(np.max(np.abs(a))) - voices.LEVEL) < 1e-6
    if name == "hibari_heart":  # its vocoder noise follows the seed
        c = voices.synthesize(TEXT, name, seed=5, use_cache=False)
        assert not np.array_equal(a[: len(c)], c[: len(a)])


def _digest(x: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(x, dtype=np.float32).tobytes()).hexdigest()


def test_new_engines_are_bit_for_bit_across_processes(tmp_path):
    here = {v: _digest(voices.synthesize(TEXT, v, seed=2, use_cache=False)) for v in NEW_ENGINES}
    code = (
        "import hashlib, json, numpy as np\n"
        "from s2g_bench.speech import voices\n"
        f"out = {{v: hashlib.sha256(np.ascontiguousarray(voices.synthesize({TEXT!r}, v, seed=2),"
        f" dtype=np.float32).tobytes()).hexdigest() for v in {NEW_ENGINES!r}}}\n"
        "print(json.dumps(out))\n"
    )
    env = {**os.environ, "S2G_CACHE": str(tmp_path / "cache")}
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
    )
    assert json.loads(proc.stdout.strip().splitlines()[-1]) == here


def test_engine_settings_are_checked():
    with pytest.raises(ConfigError, match="Pico language"):
        PicoParams("fr-FR")
    with pytest.raises(ConfigError, match="Kokoro speaker"):
        KokoroParams("af_heart")
    with pytest.raises(ConfigError, match="MBROLA voice"):
        MbrolaParams("de1")


def test_the_voice_diverse_recipe_hears_no_far_engine():
    from s2g_bench.train.recipe import load_recipe

    config = load_recipe("speech2grasp-voices", "student").config
    heard = [voices.get_voice(v) for v in voices.resolve_voices(config["voices"])]
    assert len({v.family for v in heard}) >= 3 and len({v.base_speaker for v in heard}) >= 10
    for name in voices.resolve_voices("far"):
        assert voice_tier(voices.get_voice(name), heard) == "far"
        assert voices.get_voice(name).family not in {v.family for v in heard}
