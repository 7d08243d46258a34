"""``s2g-bench say`` and ``s2g-bench transcribe``.

    s2g-bench say "grasp the mug by its handle" --voice joe --condition babble --seed 3 --out mug.wav
    s2g-bench transcribe mug.wav --asr whisper
    s2g-bench say --list                      # voices and conditions

The lead's ``s2g_bench/cli.py`` calls :func:`add_subcommands`; ``python -m
s2g_bench.speech.cli`` runs the two on their own.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING

from s2g_bench.errors import S2GError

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
        for name in voices.list_voices():
            v = voices.get_voice(name)
            print(f"voice      {name:18s} {v.split:9s} {v.description}")
        for c in acoustics.CONDITIONS.values():
            print(f"condition  {c.name:18s} {c.description}")
        return 0
    if not args.text or not args.out:
        raise SystemExit("say: TEXT and --out FILE.wav are required (or --list)")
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

    say = subparsers.add_parser("say", help="speak a command to a WAV file (16 kHz mono)")
    say.add_argument("text", nargs="?", help="the command to speak")
    say.add_argument("--voice", default="joe", help="voice name (see --list; default joe)")
    say.add_argument(
        "--condition", default="clean", choices=list(CONDITIONS), help="acoustic condition"
    )
    say.add_argument(
        "--seed", type=int, default=0, help="seed of the voice's and the room's randomness"
    )
    say.add_argument("--out", help="output WAV path")
    say.add_argument("--list", action="store_true", help="list voices and conditions")
    say.set_defaults(func=_say)
    tr = subparsers.add_parser("transcribe", help="print the transcript of an audio file")
    tr.add_argument("file", help="audio file (WAV/FLAC/OGG; converted to 16 kHz mono)")
    tr.add_argument(
        "--asr", default="whisper", choices=list(ASR_NAMES), help="which ASR (default whisper)"
    )
    tr.set_defaults(func=_transcribe)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="s2g-bench", description=__doc__.splitlines()[0])
    add_subcommands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except S2GError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
