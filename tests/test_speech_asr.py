"""Whisper tiny.en and pocketsphinx on real synthesized commands; bad audio stops before a model."""

import numpy as np
import pytest

from s2g_bench.errors import AssetError, AudioError, ConfigError
from s2g_bench.sim.catalog import Category, load_categories
from s2g_bench.speech.asr import compound_map, get_transcriber, normalize_text, word_error_rate
from s2g_bench.speech.speak import speak_command

FALLBACK = [
    Category("mug", "mug", ("coffee mug",), ("handle", "body")),
    Category("teddy_bear", "teddy bear", ("bear",), ("head",)),
    Category("banana", "banana"),
    Category("bottle", "bottle", (), ("neck", "cap")),
    Category("toothbrush", "toothbrush", ("tooth brush",), ("handle",)),
]
COMMANDS = ["grasp the mug by its handle", "pick up the banana", "grasp the bear then the bottle"]


def categories() -> list[Category]:
    try:
        return load_categories()
    except AssetError:
        return FALLBACK


def test_wer_against_an_independent_count():
    assert word_error_rate(["a b c d"], ["a x c"]) == pytest.approx(2 / 4)  # 1 sub + 1 del
    assert word_error_rate(["grasp the mug"], ["Grasp the mug."]) == 0.0
    assert word_error_rate(["a b"], ["a b c d"]) == pytest.approx(1.0)  # 2 insertions
    comp = compound_map(FALLBACK)
    assert comp == {"tooth brush": "toothbrush"}
    assert word_error_rate(["pick up the tooth brush"], ["Pick up the toothbrush."], comp) == 0.0
    assert normalize_text("Felt-tip pen!") == "felt tip pen"
    with pytest.raises(ConfigError):
        word_error_rate(["a"], [])


@pytest.mark.parametrize("asr", ["whisper", "whisper_noprompt", "whisper_fast", "pocketsphinx"])
def test_asr_transcribes_the_training_voice(asr):
    cats = categories()
    model = get_transcriber(asr, cats)
    clips = [speak_command(t, "joe", "clean", seed=i)[0] for i, t in enumerate(COMMANDS)]
    hyps = [model.transcribe(c) for c in clips]
    assert word_error_rate(COMMANDS, hyps, compound_map(cats)) <= 0.15, hyps


def test_asr_rejects_bad_audio_before_the_model():
    model = get_transcriber("whisper", None)
    for bad in (
        np.zeros(16000, np.float32),
        np.full(16000, np.nan, np.float32),
        np.zeros(0, np.float32),
    ):
        with pytest.raises(AudioError):
            model.transcribe(bad)
    stereo_44k = np.stack([speak_command(COMMANDS[1], "joe")[0]] * 2, axis=1)
    from s2g_bench.speech.audio import resample

    stereo_44k = np.stack([resample(stereo_44k[:, 0], 16000, 44100)] * 2, axis=1)
    assert "banana" in normalize_text(model.transcribe(stereo_44k, 44100))  # converted, then heard
    with pytest.raises(ConfigError, match="unknown ASR"):
        get_transcriber("sphinx3")


def test_pocketsphinx_grammar_only_answers_commands():
    model = get_transcriber("pocketsphinx", FALLBACK)
    noise = np.random.default_rng(0).standard_normal(16000).astype(np.float32) * 0.1
    text = model.transcribe(noise)
    assert text == "" or text.split()[0] in {
        "grasp",
        "pick",
        "grab",
        "hold",
        "please",
        "can",
        "first",
        "take",
    }


@pytest.mark.parametrize("asr", ["pocketsphinx", "whisper", "whisper_fast"])
def test_a_clips_transcript_does_not_depend_on_what_was_decoded_before(asr):
    """One clip, then ten others, then the first again: the same transcript, and a fresh
    decoder's. (pocketsphinx kept its cepstral mean across clips: this babble clip read "grab
    the mug" fresh and "pick up the felt pen" after the ten others.)"""
    from s2g_bench.speech.pocketsphinx_asr import PocketsphinxASR
    from s2g_bench.speech.whisper_ct2 import WhisperASR
    from s2g_bench.speech.whisper_fast import WhisperFastASR

    cats = categories()
    texts = [f"pick up the {c.display_name}" for c in cats[:11]]
    clips = [speak_command(t, "joe", "babble", seed=i)[0] for i, t in enumerate(texts)]
    make = {
        "pocketsphinx": lambda: PocketsphinxASR(cats),
        "whisper": WhisperASR,
        "whisper_fast": WhisperFastASR,
    }[asr]
    model = make()
    first = model.transcribe(clips[0])
    assert model.transcribe(clips[0]) == first
    for clip in clips[1:]:
        model.transcribe(clip)
    assert model.transcribe(clips[0]) == first == make().transcribe(clips[0])


def test_fast_whisper_decodes_a_short_window_with_a_bounded_length():
    """``whisper_fast``: the clip's frames plus 10 s of zero features (even, at most 30 s), the
    prompt before the start-of-transcript tokens, and ``max_length`` counting the prompt."""
    from s2g_bench.speech.whisper_fast import FastDecodeOptions, WhisperFastASR

    asr = get_transcriber("whisper_fast", categories())
    assert isinstance(asr, WhisperFastASR) and asr.options.beam_size == 1
    tok = asr.tokenizer
    assert asr.prompt[0] == tok.sot_prev and asr.prompt[-1] == tok.no_timestamps
    clip = speak_command(COMMANDS[2], "joe", "clean", seed=0)[0]
    feats = asr._features(clip)
    n = len(clip) // 160 + 1  # faster-whisper's frames of the clip
    assert feats.shape[1] == 80 and feats.shape[2] % 2 == 0
    assert n + 1000 <= feats.shape[2] <= n + 1001 and not feats[0, :, n + 1 :].any()
    long = asr._features(np.tile(clip, 20))  # ~50 s: cut to Whisper's 30 s window
    assert long.shape[2] == 3000
    assert asr.max_length(2.0) == len(asr.prompt) + 12 + 16
    assert asr.max_length(60.0) == 448
    bare = get_transcriber("whisper_fast", None)
    assert bare.prompt == [*tok.sot_sequence, tok.no_timestamps]
    assert "bottle" in normalize_text(bare.transcribe(clip))
    for bad in ({"pad_seconds": 31.0}, {"beam_size": 0}, {"repetition_penalty": 0.5}):
        with pytest.raises(ConfigError):
            FastDecodeOptions(**bad)
