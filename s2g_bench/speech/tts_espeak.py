"""espeak-ng synthesis, from the library shipped in the PyPI package ``espeakng-loader``.

espeak-ng has no Python synthesis API; it is driven through :mod:`ctypes`. Its wave generator
keeps state between utterances (pitch flutter and filter phases are never reset, not even by
``espeak_Terminate``), so the same text spoken twice in one process gives different samples.
``espeak_Initialize`` also seeds its random generator from the clock. Each utterance is
therefore made in a fresh child process (~30 ms) that fixes that seed: the output is then a
function of the arguments alone, the same bit for bit in every run.
"""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import dataclass

import numpy as np

from s2g_bench.errors import AssetError, AudioError

SAMPLE_RATE = 22_050  # espeak-ng's fixed output rate
RAND_SEED = 1  # espeak-ng's own random generator, which espeak_Initialize seeds from the clock


@dataclass(frozen=True)
class EspeakParams:
    """An espeak-ng voice: language plus variant, and prosody settings."""

    voice: str = "en-us"  # e.g. "en-us+m3", "en+f2" (language[+variant])
    rate: int = 160  # words per minute (80..450)
    pitch: int = 50  # base pitch, 0..100
    pitch_range: int = 50  # intonation range, 0..100 (0 is monotone)
    word_gap: int = 0  # extra pause between words, in units of 10 ms


_PARAM_IDS = {"rate": 1, "pitch": 3, "pitch_range": 4, "word_gap": 7}  # espeak_PARAMETER enum

_CHILD = """
import ctypes, json, sys
import espeakng_loader
args = json.loads(sys.argv[1])
lib = ctypes.CDLL(espeakng_loader.get_library_path())
lib.espeak_Initialize.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_char_p, ctypes.c_int]
lib.espeak_SetVoiceByName.argtypes = [ctypes.c_char_p]
lib.espeak_SetParameter.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_int]
lib.espeak_Synth.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_uint, ctypes.c_int,
                             ctypes.c_uint, ctypes.c_uint, ctypes.c_void_p, ctypes.c_void_p]
rate = lib.espeak_Initialize(2, 0, espeakng_loader.get_data_path().encode(), 0)  # SYNCHRONOUS
if rate != 22050:
    sys.exit(f"espeak_Initialize returned {rate}")
lib.espeak_ng_SetRandSeed.argtypes = [ctypes.c_long]
lib.espeak_ng_SetRandSeed(args["seed"])  # Initialize seeds it from the clock
out = bytearray()
CB = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int, ctypes.c_void_p)
@CB
def collect(wav, n, events):
    if wav and n > 0:
        out.extend(ctypes.string_at(wav, 2 * n))
    return 0
lib.espeak_SetSynthCallback(collect)
if lib.espeak_SetVoiceByName(args["voice"].encode()) != 0:
    sys.exit(f"unknown espeak-ng voice {args['voice']!r}")
for pid, value in args["params"]:
    lib.espeak_SetParameter(pid, value, 0)
text = args["text"].encode() + b"\\0"
if lib.espeak_Synth(text, len(text), 0, 1, 0, 0, None, None) != 0:  # POS_CHARACTER, CHARS_AUTO
    sys.exit("espeak_Synth failed")
lib.espeak_Synchronize()
sys.stdout.buffer.write(bytes(out))
"""


def synthesize(text: str, params: EspeakParams, timeout: float = 30.0) -> np.ndarray:
    """Speaks ``text``; returns (N,) float32 at 22.05 kHz, peak-normalised to 1.

    Raises:
        AssetError: if ``espeakng-loader`` is missing or the voice is unknown.
        AudioError: if nothing was spoken.
    """
    if not text.strip():
        raise AudioError("nothing to say: empty text")
    args = {
        "voice": params.voice,
        "text": text,
        "params": [[pid, int(getattr(params, name))] for name, pid in _PARAM_IDS.items()],
        "seed": RAND_SEED,
    }
    proc = subprocess.run(
        [sys.executable, "-c", _CHILD, json.dumps(args)],
        capture_output=True,
        timeout=timeout,
        check=False,
    )
    if proc.returncode != 0:
        raise AssetError(
            f"espeak-ng failed for voice {params.voice!r}: {proc.stderr.decode(errors='replace')[-400:]}"
        )
    audio = np.frombuffer(proc.stdout, dtype=np.int16).astype(np.float32) / 32768.0
    peak = float(np.max(np.abs(audio))) if audio.size else 0.0
    if peak < 1e-4:
        raise AudioError(f"espeak-ng produced silence for {text!r} with voice {params.voice!r}")
    return (audio / peak).astype(np.float32)
