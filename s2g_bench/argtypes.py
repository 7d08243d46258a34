"""Argument types for the ``s2g-bench`` parsers, and the output-folder check before work starts.

Each type is an argparse ``type=`` callable that returns the parsed value or raises
:class:`argparse.ArgumentTypeError` with what is allowed and the value given, so a bad flag
stops in the parser with one line such as
``s2g-bench say: error: argument --seed: must be an integer >= 0, got '-1'``.
The path types only look (nothing is created while parsing); :func:`ensure_output_dir` makes
the folder and writes a probe file in it, for a command to call before its work.
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

from s2g_bench.errors import ConfigError

AUDIO_SUFFIXES = (".wav", ".flac", ".ogg")


def int_range(lo: int | None = None, hi: int | None = None) -> Callable[[str], int]:
    """An integer type in ``[lo, hi]`` (either end open when None)."""
    allowed = (
        f"an integer in {lo}..{hi}"
        if lo is not None and hi is not None
        else f"an integer >= {lo}"
        if lo is not None
        else f"an integer <= {hi}"
        if hi is not None
        else "an integer"
    )

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {allowed}, got {text!r}") from None
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            raise argparse.ArgumentTypeError(f"must be {allowed}, got {text!r}")
        return value

    parse.__name__ = "int"
    return parse


positive_int = int_range(1)
nonnegative_int = int_range(0)
seed_int = int_range(0, 2**31 - 1)


def finite_float(text: str) -> float:
    """A finite float (no NaN or inf)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def positive_float(text: str) -> float:
    """A finite float > 0."""
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}")
    return value


def choice(names: Sequence[str], what: str) -> Callable[[str], str]:
    """One of ``names`` (listed in the message), e.g. a registered env id."""

    def parse(text: str) -> str:
        if text not in names:
            raise argparse.ArgumentTypeError(
                f"unknown {what} {text!r}; choose one of {', '.join(names)}"
            )
        return text

    parse.__name__ = what
    return parse


def _path(text: str) -> Path:
    if not text or "\0" in text:
        raise argparse.ArgumentTypeError(f"must be a non-empty path without NUL, got {text!r}")
    return Path(text).expanduser()


def folder_problem(path: Path) -> str | None:
    """Why ``path`` cannot be (made into) a writable folder, or None when it can."""
    try:
        if path.exists() and not path.is_dir():
            return f"{path} is a file, not a folder"
        probe = path
        while not probe.exists() and probe != probe.parent:
            probe = probe.parent
        if not probe.is_dir():
            return f"{path} lies under {probe}, which is a file"
        if not os.access(probe, os.W_OK | os.X_OK):
            return f"{probe} is not writable"
    except OSError as exc:  # a name too long, a loop of links
        return f"{path}: {exc.strerror}"
    return None


def output_dir(text: str) -> str:
    """A folder that exists and is writable or can be made (nothing is made here)."""
    problem = folder_problem(_path(text))
    if problem:
        raise argparse.ArgumentTypeError(f"cannot write the output folder: {problem}")
    return text


def output_file(suffixes: Sequence[str] | None = None) -> Callable[[str], str]:
    """A file path that can be written (its folder writable or makeable), ending in one of
    ``suffixes`` (any suffix when None)."""

    def parse(text: str) -> str:
        path = _path(text)
        if suffixes is not None and path.suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(f"must end in {', '.join(suffixes)}, got {text!r}")
        if path.is_dir():
            raise argparse.ArgumentTypeError(f"{text!r} is a folder, not a file")
        problem = folder_problem(path.parent)
        if problem:
            raise argparse.ArgumentTypeError(f"cannot write {text!r}: {problem}")
        return text

    parse.__name__ = "output file"
    return parse


def input_file(text: str) -> str:
    """A file that exists."""
    path = _path(text)
    if not path.is_file():
        what = "a folder" if path.is_dir() else "not found"
        raise argparse.ArgumentTypeError(f"{text!r}: {what}; expected a file")
    return text


def bounded_text(max_chars: int) -> Callable[[str], str]:
    """Printable text of 1 to ``max_chars`` characters."""

    def parse(text: str) -> str:
        if not text.strip() or len(text) > max_chars:
            raise argparse.ArgumentTypeError(
                f"must hold 1-{max_chars} characters, got {len(text)}: {text[:40]!r}"
            )
        if not text.isprintable():
            raise argparse.ArgumentTypeError(f"must be printable text, got {text[:40]!r}")
        return text

    parse.__name__ = "text"
    return parse


def ensure_output_dir(path: str | Path, *files: str) -> Path:
    """Makes ``path`` and writes (and removes) a probe file in it, before a command's work,
    so a folder that cannot take the results fails first, not after an hour; ``files`` are
    names the command will write there, which must not be folders.

    Raises:
        ConfigError: naming the folder and what is wrong.
    """
    path = Path(path).expanduser()
    problem = folder_problem(path)
    if problem is None:
        try:
            path.mkdir(parents=True, exist_ok=True)
            with tempfile.TemporaryFile(dir=path, prefix=".s2g-probe-"):
                pass
        except OSError as exc:
            problem = f"{exc.filename or path}: {exc.strerror}"
    if problem is None:
        problem = next((f"{path / f} is a folder" for f in files if (path / f).is_dir()), None)
    if problem:
        raise ConfigError(f"cannot write the output folder: {problem}")
    return path
