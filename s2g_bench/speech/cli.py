"""``s2g-bench say`` and ``s2g-bench transcribe``.

    s2g-bench say "grasp the mug by its handle" --voice joe --condition babble --seed 3 --out mug.wav
    s2g-bench transcribe mug.wav --asr whisper
    s2g-bench say --list                      # voices and conditions

The lead's ``s2g_bench/cli.py`` calls :func:`add_subcommands`; ``python -m
s2g_bench.speech.cli say ...`` runs them through :func:`s2g_bench.cli.main` (one-line errors).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING

from s2g_bench.argtypes import AUDIO_SUFFIXES, bounded_text, input_file, output_file, seed_int
from s2g_bench.errors import ConfigError

if TYPE_CHECKING:
    from s2g_bench.sim.catalog import Category


def _categories() -> Sequence[Category] | None:
    from s2g_bench.errors import AssetError
    from s2g_bench.sim.catalog import load_categories

    try:
        return load_categories()
    except (AssetError, OSError):
        return None


def _say(args: argparse.Namespace) -> int:
    from s2g_bench.speech import acoustics, voices

    if args.list:
        try:
            names = voices.list_voices()
        except ConfigError as exc:  # a broken $S2G_USER_VOICES: list the built-in voices
            print(f"note: {exc}", file=sys.stderr)
            names = (*voices.list_voices("training"), *voices.list_voices("unseen"))
        for name in names:
            v = voices.get_voice(name)
            print(f"voice      {name:18s} {v.split:9s} {v.description}")
        for c in acoustics.CONDITIONS.values():
            print(f"condition  {c.name:18s} {c.description}")
        return 0
    if not args.text or not args.out:
        raise ConfigError("say needs TEXT and --out FILE.wav (or --list)")
    from s2g_bench.speech.audio import save_wav
    from s2g_bench.speech.speak import speak_command

    wave, rate = speak_command(args.text, args.voice, args.condition, args.seed)
    save_wav(args.out, wave, rate)
    print(
        f"{args.out}: {len(wave) / rate:.2f} s, voice {args.voice}, condition {args.condition}, seed {args.seed}"
    )
    return 0


def _transcribe(args: argparse.Namespace) -> int:
    from s2g_bench.speech.asr import get_transcriber
    from s2g_bench.speech.audio import load_wav

    audio = load_wav(args.file)
    cats = _categories()
    if cats is None and args.asr in ("whisper", "pocketsphinx"):
        print(
            "note: no assets/objects/categories.json; no vocabulary prompt / grammar",
            file=sys.stderr,
        )
    print(get_transcriber(args.asr, cats).transcribe(audio))
    return 0


def add_subcommands(subparsers: argparse._SubParsersAction) -> None:
    """Adds ``say`` and ``transcribe`` to an argparse subparsers object."""
    from s2g_bench.speech.acoustics import CONDITIONS
    from s2g_bench.speech.asr import ASR_NAMES
    from s2g_bench.speech.speak import MAX_TEXT_CHARS

    say = subparsers.add_parser("say", help="speak a command to a WAV file (16 kHz mono)")
    say.add_argument(
        "text",
        nargs="?",
        type=bounded_text(MAX_TEXT_CHARS),
        help=f"the command to speak (at most {MAX_TEXT_CHARS} characters)",
    )
    say.add_argument("--voice", default="joe", help="voice name (see --list; default joe)")
    say.add_argument(
        "--condition", default="clean", choices=list(CONDITIONS), help="acoustic condition"
    )
    say.add_argument(
        "--seed",
        type=seed_int,
        default=0,
        help="seed of the voice's and the room's randomness (0 to 2**31 - 1)",
    )
    say.add_argument(
        "--out",
        type=output_file(AUDIO_SUFFIXES),
        help="output audio path: .wav, .flac or .ogg (16 kHz mono)",
    )
    say.add_argument("--list", action="store_true", help="list voices and conditions")
    say.set_defaults(func=_say)
    tr = subparsers.add_parser("transcribe", help="print the transcript of an audio file")
    tr.add_argument(
        "file", type=input_file, help="audio file (WAV/FLAC/OGG; converted to 16 kHz mono)"
    )
    tr.add_argument(
        "--asr", default="whisper", choices=list(ASR_NAMES), help="which ASR (default whisper)"
    )
    tr.set_defaults(func=_transcribe)
