"""Your own voices: an external TTS command, or a folder of recordings.

Two kinds, each usable like any built-in voice (``say``, ``speak_command``, the envs):

* **command**: a command-line template with ``{text}`` and ``{out}`` placeholders, e.g.
  ``"espeak-ng -v en-us -w {out} -- {text}"`` or ``"my-tts --text={text} --wav {out}"``. It is
  split with :func:`shlex.split` and run without a shell: the text is one argument that no
  shell parses, substituted in one pass (``{out}`` inside the text stays literal); ``{seed}``
  is also replaced when present. Templates that name a shell or a code flag (``sh``, ``bash``,
  ``cmd``, ``powershell``, ``-c``, ``-e``...) or shell syntax (``|``, ``>``, ``&&``) are
  refused (:func:`command_argv`), and text starting with ``-`` is refused where the program
  would read it as an option, unless a ``--`` token precedes ``{text}``. Output is cached by
  content hash.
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
_ENV_ERRORS: dict[str, ConfigError] = {}


def normalize_name(text: str) -> str:
    """Lowercase words only: ``"Grasp_the mug!"`` -> ``"grasp the mug"``."""
    return " ".join(re.sub(r"[^a-z0-9']+", " ", text.lower().replace("_", " ")).split())


# A template runs one program directly. These would hand the text to a parser of code.
SHELLS = frozenset(
    "sh bash dash zsh ksh mksh ash csh tcsh fish busybox cmd powershell pwsh eval".split()
)
CODE_FLAGS = frozenset({"-c", "/c", "/k", "-e", "--eval", "--command", "-command"})
SHELL_SYNTAX = frozenset({"|", "||", "&", "&&", ";", ">", ">>", "<", "<<", "2>", "&>", "2>&1"})
_PLACEHOLDER = re.compile(r"\{(text|out|seed)\}")


def command_argv(template: str) -> list[str]:
    """The template's tokens (:func:`shlex.split`), checked to run one program without a shell.

    Raises:
        ConfigError: no ``{text}`` or ``{out}``; a shell or code interpreter flag (``sh``,
            ``bash``, ``cmd``, ``-c``, ``-e``...); shell syntax (``|``, ``>``, ``&&``...).
    """
    try:
        argv = shlex.split(template)
    except ValueError as exc:  # an unclosed quote
        raise ConfigError(f"command template {template!r}: {exc}") from exc
    joined = " ".join(argv)
    if not argv or "{text}" not in joined or "{out}" not in joined:
        raise ConfigError(f"command template needs {{text}} and {{out}} placeholders: {template!r}")
    if _PLACEHOLDER.search(argv[0]):
        raise ConfigError(f"command template {template!r}: the program must not be a placeholder")
    for tok in argv:
        words = tok.split()
        program = Path(words[0]).name.lower().removesuffix(".exe") if words else ""
        if program in SHELLS or tok.lower() in CODE_FLAGS:
            raise ConfigError(
                f"command template {template!r}: {tok!r} would run the text as code; a template "
                "runs one TTS program directly (no shell, no -c/-e), with {text} as one argument"
            )
        if tok in SHELL_SYNTAX:
            raise ConfigError(
                f"command template {template!r}: {tok!r} is shell syntax, and templates run "
                "without a shell; write the output to {out} instead"
            )
    return argv


def fill_template(argv: list[str], text: str, out: str, seed: int) -> list[str]:
    """Replaces ``{text}``, ``{out}`` and ``{seed}`` in one pass over each token, so a
    placeholder inside the text stays literal.

    Raises:
        ConfigError: the text holds a NUL, or would reach the program as an option (it starts
            with ``-`` where a token starts with ``{text}`` and no ``--`` token comes before).
    """
    if "\0" in text:
        raise ConfigError(f"text to speak holds a NUL character: {text[:40]!r}")
    values = {"text": text, "out": out, "seed": str(seed)}
    args = []
    for k, tok in enumerate(argv):
        if tok.startswith("{text}") and text.startswith("-") and "--" not in argv[:k]:
            raise ConfigError(
                f"text {text[:40]!r} starts with '-': {argv[0]} would read it as an option "
                "(put a '--' token before {text} in the template to pass such text)"
            )
        args.append(_PLACEHOLDER.sub(lambda m: values[m.group(1)], tok))
    return args


def add_command_voice(
    name: str, template: str, *, timeout: float = 60.0, replace: bool = False
) -> Voice:
    """Registers a voice that runs ``template`` (with ``{text}`` and ``{out}``) per utterance
    (see :func:`command_argv` for what a template may hold and :func:`fill_template`)."""
    argv = command_argv(template)

    def synth(text: str, seed: int) -> tuple[np.ndarray, int]:
        import soundfile as sf

        with tempfile.TemporaryDirectory() as tmp:
            out = str(Path(tmp) / "out.wav")
            args = fill_template(argv, text, out, seed)
            try:
                proc = subprocess.run(
                    args,
                    capture_output=True,
                    timeout=timeout,
                    check=False,
                    stdin=subprocess.DEVNULL,
                )
            except (OSError, subprocess.TimeoutExpired) as exc:
                raise AudioError(f"voice {name!r}: cannot run {args[0]!r}: {exc}") from exc
            if proc.returncode != 0 or not Path(out).exists():
                err = proc.stderr.decode(errors="replace")[-300:]
                raise AudioError(
                    f"voice {name!r}: command exited {proc.returncode} without {out}: {err}"
                )
            try:
                data, rate = sf.read(out, dtype="float32", always_2d=False)
            except (RuntimeError, OSError) as exc:
                raise AudioError(f"voice {name!r}: its output is not audio: {exc}") from exc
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
    """Registers the voices listed in a JSON file (see the module docstring).

    Raises:
        ConfigError: the file is missing or not of that form, or a voice in it is refused.
    """
    path = Path(path).expanduser()
    try:
        entries = json.loads(path.read_text())["voices"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ConfigError(f"{path}: expected {{'voices': [...]}}: {exc}") from exc
    if not isinstance(entries, list):
        raise ConfigError(f"{path}: 'voices' must be a list, got {entries!r}")
    voices = []
    for entry in entries:
        if not isinstance(entry, dict) or not isinstance(entry.get("name"), str):
            raise ConfigError(f"{path}: each voice needs a 'name', got {entry!r}")
        kind = "folder" if "folder" in entry else "command" if "command" in entry else None
        if kind is None or not isinstance(entry[kind], str):
            raise ConfigError(f"{path}: voice {entry!r} needs 'folder' or 'command' (a string)")
        if kind == "folder":
            folder = Path(entry["folder"]).expanduser()
            folder = folder if folder.is_absolute() else path.parent / folder
            voices.append(add_folder_voice(entry["name"], folder, replace=True))
        else:
            voices.append(add_command_voice(entry["name"], entry["command"], replace=True))
    return voices


def load_env_voices() -> None:
    """Registers the voices of ``$S2G_USER_VOICES`` once per distinct value.

    A file that cannot be read (missing, not JSON, a refused voice) raises nothing here, so
    the built-in voices work whatever the variable says; :func:`env_voices_error` keeps the
    error for the lookups that need a user voice."""
    path = os.environ.get("S2G_USER_VOICES")
    if path and path not in _LOADED_ENV:
        _LOADED_ENV.add(path)
        try:
            load_voice_file(path)
        except ConfigError as exc:
            _ENV_ERRORS[path] = ConfigError(f"$S2G_USER_VOICES={path}: {exc}")


def env_voices_error() -> ConfigError | None:
    """Why ``$S2G_USER_VOICES``'s file could not be read, or None (unset or read)."""
    path = os.environ.get("S2G_USER_VOICES")
    return _ENV_ERRORS.get(path) if path else None
