"""The speech side: commands, a voice bank, room acoustics, and Whisper / pocketsphinx.

Heavy dependencies (onnxruntime, CTranslate2, torch, pyroomacoustics) load on first use; the
names below are imported lazily from their modules.

    from s2g_bench.speech import speak_command, resolve_voices, get_transcriber
    wave, rate = speak_command("grasp the mug by its handle", "joe", "babble", seed=3)
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "speak_command": "speak",
    "SpeechSampler": "speak",
    "pad_to": "speak",
    "resolve_voices": "voices",
    "list_voices": "voices",
    "get_voice": "voices",
    "synthesize": "voices",
    "CONDITIONS": "acoustics",
    "Augmenter": "acoustics",
    "get_transcriber": "asr",
    "word_error_rate": "asr",
    "WhisperSpeechEncoder": "whisper_encoder",
    "get_encoder": "whisper_encoder",
    "Command": "commands",
    "sample_commands": "commands",
    "add_command_voice": "user_voices",
    "add_folder_voice": "user_voices",
    "prepare": "audio",
    "load_wav": "audio",
    "save_wav": "audio",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(f"s2g_bench.speech.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module 's2g_bench.speech' has no attribute {name!r}")
