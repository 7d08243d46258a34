"""The frozen Whisper encoder in PyTorch: weights read from CTranslate2, fidelity, tokens, speed."""

import numpy as np
import pytest
import torch

from s2g_bench.speech.ct2_reader import read_variables
from s2g_bench.speech.speak import speak_command
from s2g_bench.speech.whisper_ct2 import model_dir
from s2g_bench.speech.whisper_encoder import WhisperSpeechEncoder, get_encoder, log_mel, pool_tokens


@pytest.fixture(scope="module")
def clip() -> np.ndarray:
    return speak_command(
        "pick up the water bottle and then the teddy bear", "joe", "clean", seed=2
    )[0]


@pytest.fixture(scope="module")
def padded_reference(clip):
    """faster-whisper's own features, zero-padded to 30 s, encoded by CTranslate2 in float32."""
    import ctranslate2
    from faster_whisper.audio import pad_or_trim
    from faster_whisper.feature_extractor import FeatureExtractor

    features = FeatureExtractor()(clip)
    model = ctranslate2.models.Whisper(
        str(model_dir()), device="cpu", compute_type="float32", intra_threads=2
    )
    padded = pad_or_trim(features)[None].astype(np.float32)
    out = np.array(model.encode(ctranslate2.StorageView.from_array(padded), to_cpu=True))
    return features, padded, out  # (80, T), (1, 80, 3000), (1, 1500, 384)


def _cos(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return (a * b).sum(-1) / np.linalg.norm(a, axis=-1) / np.linalg.norm(b, axis=-1)


def test_ct2_reader_finds_the_encoder():
    v = read_variables(model_dir() / "model.bin", prefix="encoder/")
    assert v["encoder/conv1/weight"].shape == (384, 80, 3)
    assert v["encoder/position_encodings/encodings"].shape == (1500, 384)
    assert (
        sum(k.split("/")[1].startswith("layer_") and k.split("/")[1] != "layer_norm" for k in v)
        == 4 * 12
    )


def test_features_and_padded_encoding_match_ctranslate2(clip, padded_reference):
    features, padded, ref = padded_reference
    enc = get_encoder()
    mel = log_mel(torch.from_numpy(clip), enc.filters).numpy()
    np.testing.assert_allclose(mel, features[:, : mel.shape[1]], atol=1e-4)
    with torch.no_grad():
        ours = enc.encoder(torch.from_numpy(padded)).numpy()
    np.testing.assert_allclose(ours, ref, atol=1e-3)  # same weights, same maths as CT2 float32


def test_real_length_tokens_stay_close_to_the_padded_ones(clip, padded_reference):
    _, _, ref = padded_reference
    for pad, floor in ((0.0, 0.85), (1.0, 0.93)):
        enc = WhisperSpeechEncoder(k=8, pad_seconds=pad)
        frames = enc.frames(clip)
        ref_frames = torch.from_numpy(ref[0, : len(frames)])
        tokens, ref_tokens = enc(clip), pool_tokens(ref_frames, 8)
        assert tokens.shape == (9, 384) and tokens.dtype == torch.float32
        assert _cos(tokens, ref_tokens).min() > floor, pad
        assert _cos(frames, ref_frames).mean() > floor, pad


def test_tokens_pool_the_frames():
    frames = torch.arange(40.0).repeat(384, 1).T  # (40, 384), frame i holds i
    tokens = pool_tokens(frames, 4)
    assert tokens.shape == (5, 384)
    assert tokens[0, 0] == pytest.approx(19.5)  # [SUMMARY]: the mean
    assert tokens[1:, 0].tolist() == pytest.approx(
        [4.5, 14.5, 24.5, 34.5]
    )  # [UTTER]: segment means
    assert get_encoder(k=3)(
        np.random.default_rng(0).standard_normal(16000).astype(np.float32) * 0.1
    ).shape == (4, 384)


def test_encoder_runs_on_the_real_length_not_30_s(clip):
    """What makes the direct path fast: it encodes the clip plus 1 s, not 30 s of padding.

    The latency ratio itself (encoder vs transcription) is printed side by side by
    ``benchmarks/speech_bench.py``; wall-clock assertions do not belong in tests.
    """
    enc = get_encoder()
    frames = enc.frames(clip)
    seconds = len(clip) / 16_000
    assert frames.shape[1] == 384
    # Whisper's encoder yields 50 frames a second; 30 s of padding would give 1500.
    assert frames.shape[0] <= 50 * (seconds + 0.1)
    assert enc(clip).shape == (9, 384)
