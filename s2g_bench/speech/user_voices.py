"""Your own voices: an external TTS command, or a folder of recordings.

Two kinds, each usable like any built-in voice (``say``, ``speak_command``, the envs):

* **command**: a command-line template with ``{text}`` and ``{out}`` placeholders, e.g.
  ``"espeak-ng -v en-us -w {out} {text}"`` or ``"my-tts --text {text} --wav {out}"``. It is
  split with :func:`shlex.split` and run without a shell (the text is one argument, never
  parsed); ``{seed}`` is also replaced when present. Output is cached by content hash.
* **folder**: WAV (or FLAC/OGG) files named by their command, e.g.
  ``grasp the mug by its handle.wav`` or ``grasp_the_mug_by_its_handle.wav``; names are
  matched case-, punctuation- and separator-insensitively. :func:`folder_texts` lists them,
  so an evaluation can use exactly the commands that were recorded.

Register in code with :func:`add_command_voice` / :func:`add_folder_voice`, or list voices in a
JSON file named by the environment variable ``S2G_USER_VOICES``:
``{"voices": [{"name": "me", "folder": "~/rec"}, {"name": "say", "command": "..."}]}``.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from s2g_bench.errors import AudioError, ConfigError
from s2g_bench.speech.voice_bank import Voice, register_voice

AUDIO_SUFFIXES = (".wav", ".flac", ".ogg")
_LOADED_ENV: set[str] = set()


def normalize_name(text: str) -> str:
    """Lowercase words only: ``"Grasp_the mug!"`` -> ``"grasp the mug"``."""
    return " ".join(re.sub(r"[^a-z0-9']+", " ", text.lower().replace("_", " ")).split())


def add_command_voice(
    name: str, template: str, *, timeout: float = 60.0, replace: bool = False
) -> Voice:
    """Registers a voice that runs ``template`` (with ``{text}`` and ``{out}``) per utterance."""
    if "{text}" not in template or "{out}" not in template:
        raise ConfigError(f"command template needs {{text}} and {{out}} placeholders: {template!r}")
    argv = shlex.split(template)

    def synth(text: str, seed: int) -> tuple[np.ndarray, int]:
        import soundfile as sf

        with tempfile.TemporaryDirectory() as tmp:
            out = str(Path(tmp) / "out.wav")
            args = [
                a.replace("{text}", text).replace("{out}", out).replace("{seed}", str(seed))
                for a in argv
            ]
            try:
                proc = subprocess.run(args, capture_output=True, timeout=timeout, check=False)
            except (OSError, subprocess.TimeoutExpired) as exc:
                raise AudioError(f"voice {name!r}: cannot run {args[0]!r}: {exc}") from exc
            if proc.returncode != 0 or not Path(out).exists():
                err = proc.stderr.decode(errors="replace")[-300:]
                raise AudioError(
                    f"voice {name!r}: command exited {proc.returncode} without {out}: {err}"
                )
            data, rate = sf.read(out, dtype="float32", always_2d=False)
        return data, int(rate)

    voice = Voice(
        name,
        "command",
        "user",
        f"external command: {template}",
        synth=synth,
        spec={"template": template},
    )
    register_voice(voice, replace=replace)
    return voice


def _folder_index(folder: Path) -> dict[str, Path]:
    if not folder.is_dir():
        raise ConfigError(f"voice folder not found: {folder}")
    index = {
        normalize_name(p.stem): p
        for p in sorted(folder.iterdir())
        if p.suffix.lower() in AUDIO_SUFFIXES
    }
    if not index:
        raise ConfigError(f"voice folder {folder} holds no {'/'.join(AUDIO_SUFFIXES)} files")
    return index


def folder_texts(folder: str | Path) -> list[str]:
    """The commands recorded in ``folder`` (normalised file names), sorted."""
    return sorted(_folder_index(Path(folder).expanduser()))


def add_folder_voice(name: str, folder: str | Path, *, replace: bool = False) -> Voice:
    """Registers a voice whose utterances are the recordings in ``folder``."""
    folder = Path(folder).expanduser().resolve()
    index = _folder_index(folder)

    def synth(text: str, seed: int) -> tuple[np.ndarray, int]:
        import soundfile as sf

        path = index.get(normalize_name(text))
        if path is None:
            raise AudioError(
                f"voice {name!r} has no recording of {text!r} in {folder} ({len(index)} recordings; "
                "see folder_texts())"
            )
        try:
            data, rate = sf.read(str(path), dtype="float32", always_2d=False)
        except (RuntimeError, OSError) as exc:
            raise AudioError(f"cannot read {path}: {exc}") from exc
        return data, int(rate)

    voice = Voice(
        name, "folder", "user", f"recordings in {folder}", synth=synth, spec={"folder": str(folder)}
    )
    register_voice(voice, replace=replace)
    return voice


def load_voice_file(path: str | Path) -> list[Voice]:
    """Registers the voices listed in a JSON file (see the module docstring)."""
    path = Path(path).expanduser()
    try:
        entries = json.loads(path.read_text())["voices"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ConfigError(f"{path}: expected {{'voices': [...]}}: {exc}") from exc
    voices = []
    for entry in entries:
        if "folder" in entry:
            folder = Path(entry["folder"]).expanduser()
            folder = folder if folder.is_absolute() else path.parent / folder
            voices.append(add_folder_voice(entry["name"], folder, replace=True))
        elif "command" in entry:
            voices.append(add_command_voice(entry["name"], entry["command"], replace=True))
        else:
            raise ConfigError(f"{path}: voice {entry!r} needs 'folder' or 'command'")
    return voices


def load_env_voices() -> None:
    """Registers the voices of ``$S2G_USER_VOICES`` once per distinct value."""
    path = os.environ.get("S2G_USER_VOICES")
    if path and path not in _LOADED_ENV:
        _LOADED_ENV.add(path)
        load_voice_file(path)
