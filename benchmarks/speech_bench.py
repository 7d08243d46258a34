"""Speech benchmark: TTS time, WER per ASR x voice x condition, transcription vs encoder latency.

    python benchmarks/speech_bench.py                 # the default run (see --help for sizes)
    python benchmarks/speech_bench.py --n 50 --grid-n 4 --out speech_bench.json

Sections, all on commands drawn from the object library (train phrasings, seed 0):

1. The training voice ``joe`` on ``--n`` commands (default 200), clean: WER of Whisper tiny.en
   padded to 30 s with and without its prompt (the Whisper cascade's ASR), of the fast Whisper
   (``whisper_fast``: the command plus 10 s, greedy, the same prompt; the fast cascade's ASR)
   and of pocketsphinx (grammar); their transcription latency and the encoder-token latency on
   the same clips, side by side; fidelity of the real-length encoder against the padded CT2
   one; the fast Whisper's WER and latency against its padding (``--fast-pads``, on the first
   ``--cond-n`` clips). Then both Whispers (prompt) in each noisy condition (``--conditions``,
   default all) on the first ``--cond-n`` (default 100) of those commands, timed side by side.
2. The grid: every ASR x voice x condition on the first ``--grid-n`` of those commands (0 skips
   it).

TTS is timed with the cache bypassed (every clip is synthesized) unless ``--cached-tts``.
Latencies are wall-clock on this machine, interleaved clip by clip so that load from other
processes hits every ASR alike.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np
import torch

from s2g_bench.sim.catalog import load_categories
from s2g_bench.speech import acoustics, voices
from s2g_bench.speech.asr import compound_map, get_transcriber, word_error_rate
from s2g_bench.speech.commands import sample_commands
from s2g_bench.speech.whisper_encoder import WhisperSpeechEncoder, get_encoder, pool_tokens

WHISPERS = ("whisper", "whisper_fast")  # the two cascades' ASRs, compared in every section


def stats(seconds: list[float]) -> dict[str, float]:
    ms = np.asarray(seconds) * 1000
    return {
        "median_ms": float(np.median(ms)),
        "p95_ms": float(np.percentile(ms, 95)),
        "mean_ms": float(ms.mean()),
    }


def synthesize_all(
    texts: list[str], voice: str, timing: dict, cached: bool = False
) -> list[np.ndarray]:
    clips, spent = [], 0.0
    for i, text in enumerate(texts):
        t0 = time.perf_counter()
        clips.append(voices.synthesize(text, voice, seed=i, use_cache=cached))
        spent += time.perf_counter() - t0
    audio = sum(len(c) for c in clips) / 16000
    entry = timing.setdefault(voice, {"utterances": 0, "seconds": 0.0, "audio_s": 0.0})
    entry["utterances"] += len(clips)
    entry["seconds"] += spent
    entry["audio_s"] += audio
    return clips


def fidelity(clips: list[np.ndarray], pads: tuple[float, ...]) -> dict[str, dict[str, float]]:
    """Cosine of real-length (+pad) tokens and frames to the 30 s padded CT2 float32 encoding."""
    import ctranslate2
    from faster_whisper.audio import pad_or_trim
    from faster_whisper.feature_extractor import FeatureExtractor

    from s2g_bench.speech.whisper_ct2 import default_threads, model_dir

    ct2 = ctranslate2.models.Whisper(
        str(model_dir()), compute_type="float32", intra_threads=default_threads()
    )
    fe, encoders = FeatureExtractor(), {p: WhisperSpeechEncoder(8, p) for p in pads}
    out: dict[str, dict[str, list[float]]] = {
        str(p): {"token_cos_mean": [], "token_cos_min": [], "frame_cos": [], "ms": []} for p in pads
    }
    for clip in clips:
        padded = pad_or_trim(fe(clip))[None].astype(np.float32)
        ref = torch.from_numpy(
            np.array(ct2.encode(ctranslate2.StorageView.from_array(padded), to_cpu=True))[0]
        )
        for p, enc in encoders.items():
            t0 = time.perf_counter()
            frames = enc.frames(clip)
            dt = time.perf_counter() - t0
            ref_frames = ref[: len(frames)]
            tok_cos = torch.cosine_similarity(
                pool_tokens(frames, 8), pool_tokens(ref_frames, 8), dim=-1
            )
            r = out[str(p)]
            r["token_cos_mean"].append(float(tok_cos.mean()))
            r["token_cos_min"].append(float(tok_cos.min()))
            r["frame_cos"].append(float(torch.cosine_similarity(frames, ref_frames, dim=-1).mean()))
            r["ms"].append(dt * 1000)
    return {
        p: {
            "token_cos_mean": float(np.mean(r["token_cos_mean"])),
            "token_cos_min": float(np.min(r["token_cos_min"])),
            "frame_cos_mean": float(np.mean(r["frame_cos"])),
            "median_ms": float(np.median(r["ms"])),
        }
        for p, r in out.items()
    }


def fast_pads(
    clips: list[np.ndarray], texts: list[str], pads: list[float], cats, comp
) -> dict[str, dict[str, float]]:
    """The fast Whisper's WER and median latency against its padding (seconds of zero features)."""
    from s2g_bench.speech.whisper_ct2 import command_prompt
    from s2g_bench.speech.whisper_fast import FastDecodeOptions, WhisperFastASR

    prompt = command_prompt([c.display_name for c in cats])
    asrs = {
        p: WhisperFastASR(options=FastDecodeOptions(pad_seconds=p, initial_prompt=prompt))
        for p in pads
    }
    hyps: dict[float, list[str]] = {p: [] for p in pads}
    lat: dict[float, list[float]] = {p: [] for p in pads}
    for clip in clips:
        for p, asr in asrs.items():
            t0 = time.perf_counter()
            hyps[p].append(asr.transcribe(clip))
            lat[p].append(time.perf_counter() - t0)
    return {str(p): {"wer": word_error_rate(texts, hyps[p], comp), **stats(lat[p])} for p in pads}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200, help="commands for joe, clean")
    parser.add_argument(
        "--cond-n", type=int, default=100, help="commands for joe per noisy condition"
    )
    parser.add_argument(
        "--grid-n", type=int, default=6, help="commands per ASR x voice x condition cell"
    )
    parser.add_argument(
        "--fidelity-n", type=int, default=40, help="clips for the encoder fidelity check"
    )
    parser.add_argument(
        "--voices",
        default="all",
        help="voices for the grid: a set (all, unseen...) or names, comma-separated",
    )
    parser.add_argument(
        "--conditions",
        default="all",
        help="noisy conditions of section 1, comma-separated (all: every one but clean)",
    )
    parser.add_argument(
        "--fast-pads",
        default="1,5,10",
        help="seconds of padding for the fast Whisper's sweep, comma-separated ('' skips it)",
    )
    parser.add_argument(
        "--cached-tts", action="store_true", help="read synthesized clips from the speech cache"
    )
    parser.add_argument("--out", type=Path, help="write the results as JSON here")
    args = parser.parse_args()
    started = time.perf_counter()
    cats = load_categories()
    comp = compound_map(cats)
    texts = [c.text for c in sample_commands(args.n, 0, cats)]
    conditions = list(acoustics.CONDITIONS)
    noisy_conditions = conditions[1:] if args.conditions == "all" else args.conditions.split(",")
    asrs = {
        name: get_transcriber(name, cats)
        for name in ("whisper", "whisper_noprompt", "whisper_fast", "pocketsphinx")
    }
    encoder = get_encoder()
    timing: dict = {}
    results: dict = {
        "n": args.n,
        "cond_n": min(args.cond_n, args.n),
        "grid_n": args.grid_n,
        "cpu_count": os.cpu_count(),
        "torch_threads": torch.get_num_threads(),
        "cached_tts": args.cached_tts,
    }

    # 1. Training voice on n commands.
    clean = synthesize_all(texts, "joe", timing, args.cached_tts)
    print(
        f"joe: {len(clean)} commands, mean {np.mean([len(c) for c in clean]) / 16000:.2f} s of audio",
        flush=True,
    )
    hyps: dict[str, list[str]] = {name: [] for name in asrs}
    lat: dict[str, list[float]] = {k: [] for k in (*hyps, "encoder")}
    for clip in clean:
        for name in hyps:
            t0 = time.perf_counter()
            hyps[name].append(asrs[name].transcribe(clip))
            lat[name].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        encoder(clip)
        lat["encoder"].append(time.perf_counter() - t0)
    train = {f"{name}/clean": word_error_rate(texts, h, comp) for name, h in hyps.items()}
    noisy_latency: dict[str, dict] = {}
    for cond in noisy_conditions:
        noisy = [acoustics.apply_seeded(c, cond, i) for i, c in enumerate(clean[: args.cond_n])]
        heard: dict[str, list[str]] = {name: [] for name in WHISPERS}
        spent: dict[str, list[float]] = {name: [] for name in WHISPERS}
        for x in noisy:  # interleaved, as on clean speech
            for name in WHISPERS:
                t0 = time.perf_counter()
                heard[name].append(asrs[name].transcribe(x))
                spent[name].append(time.perf_counter() - t0)
        for name in WHISPERS:
            train[f"{name}/{cond}"] = word_error_rate(texts[: args.cond_n], heard[name], comp)
            noisy_latency[f"{name}/{cond}"] = stats(spent[name])
            print(f"  {name:12s} {cond:13s} WER {train[f'{name}/{cond}']:.3f}", flush=True)
    results["training_voice_wer"] = train
    results["latency_clean_joe"] = {k: stats(v) for k, v in lat.items()}
    results["latency_noisy_joe"] = noisy_latency
    pads = [float(p) for p in args.fast_pads.split(",") if p]
    results["fast_pads"] = (
        fast_pads(clean[: args.cond_n], texts[: args.cond_n], pads, cats, comp) if pads else {}
    )
    results["examples"] = [
        (t, h)
        for t, h in zip(texts, hyps["whisper"], strict=True)
        if word_error_rate([t], [h], comp) > 0
    ][:8]
    results["fidelity"] = fidelity(clean[: args.fidelity_n], (0.0, 1.0, 2.0, 5.0))

    # 2. Grid.
    grid: dict = {}
    sub = texts[: args.grid_n]
    selection = args.voices.split(",") if "," in args.voices else args.voices
    for voice in voices.resolve_voices(selection) if args.grid_n else ():
        base = (
            clean[: args.grid_n]
            if voice == "joe"
            else synthesize_all(sub, voice, timing, args.cached_tts)
        )
        for cond in conditions:
            clips = [acoustics.apply_seeded(c, cond, i) for i, c in enumerate(base)]
            for name in (*WHISPERS, "pocketsphinx"):
                grid[f"{name}/{voice}/{cond}"] = word_error_rate(
                    sub, [asrs[name].transcribe(x) for x in clips], comp
                )
        row = "  ".join(
            f"{c}: w {grid[f'whisper/{voice}/{c}']:.2f} wf {grid[f'whisper_fast/{voice}/{c}']:.2f}"
            f" ps {grid[f'pocketsphinx/{voice}/{c}']:.2f}"
            for c in conditions
        )
        print(f"  {voice:16s} {row}", flush=True)
    results["grid_wer"] = grid
    results["tts"] = {
        v: {
            "ms_per_utterance": 1000 * t["seconds"] / t["utterances"],
            "real_time_factor": t["seconds"] / t["audio_s"],
            "utterances": t["utterances"],
        }
        for v, t in timing.items()
    }
    results["wall_s"] = time.perf_counter() - started
    report(results, conditions)
    if args.out:
        args.out.write_text(json.dumps(results, indent=2))


def report(r: dict, conditions: list[str]) -> None:
    how = "read from the cache" if r.get("cached_tts") else "cache bypassed"
    print(f"\n== TTS time per utterance ({how}) ==")
    for v, t in r["tts"].items():
        print(
            f"  {v:16s} {t['ms_per_utterance']:7.1f} ms  RTF {t['real_time_factor']:.3f}  ({t['utterances']} utterances)"
        )
    print(
        f"\n== Training voice joe: WER ({r['n']} commands clean, {r['cond_n']} per noisy condition) =="
    )
    for k, w in r["training_voice_wer"].items():
        print(f"  {k:24s} {w:.3f}")
    print(f"\n== Latency on the same {r['n']} clean clips (median / p95 ms) ==")
    for k, s in r["latency_clean_joe"].items():
        print(f"  {k:18s} {s['median_ms']:7.1f} / {s['p95_ms']:7.1f}")
    lat = r["latency_clean_joe"]
    print(
        f"  encoder / whisper transcription (median): {lat['encoder']['median_ms'] / lat['whisper']['median_ms']:.3f}"
    )
    print(
        f"  whisper / whisper_fast transcription (median): {lat['whisper']['median_ms'] / lat['whisper_fast']['median_ms']:.2f}x"
    )
    if r["latency_noisy_joe"]:
        print(
            f"\n== Latency on the first {r['cond_n']} clips in each noisy condition (median / p95 ms) =="
        )
        for k, s in r["latency_noisy_joe"].items():
            print(f"  {k:28s} {s['median_ms']:7.1f} / {s['p95_ms']:7.1f}")
    if r["fast_pads"]:
        print(f"\n== Fast Whisper against its padding ({r['cond_n']} clean clips) ==")
        for p, f in r["fast_pads"].items():
            print(f"  pad {p:>5s} s: WER {f['wer']:.3f}  median {f['median_ms']:6.1f} ms")
    print("\n== Encoder fidelity vs 30 s padded CT2 float32 (pad = zero seconds appended) ==")
    for p, f in r["fidelity"].items():
        print(
            f"  pad {p:>4s} s: token cos mean {f['token_cos_mean']:.4f} min {f['token_cos_min']:.4f}  frame cos {f['frame_cos_mean']:.4f}  {f['median_ms']:.1f} ms"
        )
    if r["grid_wer"]:
        print(
            f"\n== WER grid, {r['grid_n']} commands per cell (whisper | whisper_fast | pocketsphinx) =="
        )
        print("  " + " " * 16 + "".join(f"{c:>21s}" for c in conditions))
        names = sorted({k.split("/")[1] for k in r["grid_wer"]}, key=list(r["tts"]).index)
        g = r["grid_wer"]
        for v in names:
            cells = "".join(
                f"{g[f'whisper/{v}/{c}']:>7.2f}|{g[f'whisper_fast/{v}/{c}']:.2f}|{g[f'pocketsphinx/{v}/{c}']:<7.2f}"
                for c in conditions
            )
            print(f"  {v:16s}{cells}")
    print(f"\nwall time {r['wall_s']:.0f} s")


if __name__ == "__main__":
    main()
