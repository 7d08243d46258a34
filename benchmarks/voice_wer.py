"""Whisper tiny.en's WER on each voice of the bank, clean speech: the voice bank's admission check.

    python benchmarks/voice_wer.py                          # every built-in voice, 20 commands
    python benchmarks/voice_wer.py --voices diverse far --n 40 --out voice_wer.json

Commands are the grammar's (train phrasings, seed 0, as ``speech_bench.py`` draws them), each
spoken with seed ``i``; the ASR is the Whisper cascade's (``whisper``: int8, prompted with
example commands and the object names). A voice joins the bank when its WER is at most
``--max-wer`` (25%); the table marks those above it. ``docs/speech.md`` holds the figures.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from s2g_bench.sim.catalog import load_categories
from s2g_bench.speech import voices
from s2g_bench.speech.asr import compound_map, get_transcriber, word_error_rate
from s2g_bench.speech.commands import sample_commands


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--voices", nargs="+", default=["training", "diverse", "near", "far"])
    parser.add_argument("--n", type=int, default=20, help="commands per voice")
    parser.add_argument("--max-wer", type=float, default=0.25)
    parser.add_argument("--out", type=Path, default=None, help="JSON of every figure")
    args = parser.parse_args()

    categories = load_categories()
    texts = [c.text for c in sample_commands(args.n, 0, categories)]
    asr, compounds = get_transcriber("whisper", categories), compound_map(categories)
    rows = []
    print("| voice | set | engine | WER | admitted |\n|---|---|---|---|---|")
    for name in voices.resolve_voices(args.voices):
        voice, t0 = voices.get_voice(name), time.perf_counter()
        hyps = [asr.transcribe(voices.synthesize(t, name, seed=i)) for i, t in enumerate(texts)]
        wer = word_error_rate(texts, hyps, compounds)
        row = {"voice": name, "set": voice.split, "engine": voice.engine, "wer": wer}
        row["seconds"] = round(time.perf_counter() - t0, 1)
        row["errors"] = [(r, h) for r, h in zip(texts, hyps, strict=True) if r != h.lower()][:5]
        rows.append(row)
        ok = "yes" if wer <= args.max_wer else "no"
        print(f"| {name} | {voice.split} | {voice.engine} | {100 * wer:.1f}% | {ok} |", flush=True)
    if args.out:
        args.out.write_text(json.dumps({"n": args.n, "rows": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
