"""Where the time goes: per-stage throughput of the benchmark on this machine, side by side.

    .venv/bin/python benchmarks/throughput.py                    # all sections, 2 threads
    .venv/bin/python benchmarks/throughput.py --threads 1 --sections detection --suite quick
    .venv/bin/python benchmarks/throughput.py --out throughput.json

About 2 minutes on a quiet 2-core CPU with the defaults (most of it the students' detection
rounds and the ASRs); run it on a quiet machine, every figure is a wall time. Sections:

* ``stages``: items per second of each stage, each item passed through every stage in turn so
  the stages share the machine's state: speech synthesis (Piper ``joe``, uncached), room
  acoustics (each noisy condition), each ASR (Whisper, pocketsphinx), the Whisper encoder, the
  detector (the teacher's forward one item at a time and in batches of ``--batch-size``), the
  map decoding, physics (``env.step``, one grasp attempt) and rendering (``env.reset``).
* ``latency``: the direct-speech policy (``speech2grasp``) one item at a time: its encoder,
  projector and detector forward (image encoder, fusion, decoder) timed alone on each item, then
  its end-to-end ``act`` on the same input; the check is that ``act``'s median is within 1.3x of
  the sum of the three stages' medians.
* ``detection``: each policy's detection throughput on the suite's conditions, one ``act``
  call per (item, condition) as before batching, against ``act_batch`` as ``evaluate`` calls it
  (every condition of a few items a call), in ``--rounds`` rounds that alternate which path goes
  first, caches emptied before each; with the S / U / H of both and their largest rectangle
  difference.

How a suite scales with workers and Ray nodes is ``benchmarks/scaling.py``'s.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch


def shipped_students() -> list[str]:
    """The shipped policies whose card says ``kind = "student"``."""
    from s2g_bench.policies.registry import known_policies, policy_origin, read_card

    return [
        name
        for name in known_policies()
        if policy_origin(name) == "shipped" and read_card(name).get("kind") == "student"
    ]


def timed(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> tuple[Any, float]:
    """``fn(*args, **kwargs)`` and its wall time in seconds."""
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0


def clock(
    t: dict[str, list[float]], key: str, fn: Callable[..., Any], *args: Any, **kw: Any
) -> Any:
    """``fn(*args, **kw)``, its wall time appended to ``t[key]``."""
    out, seconds = timed(fn, *args, **kw)
    t.setdefault(key, []).append(seconds)
    return out


def _row(name: str, unit: str, seconds: list[float], per: int = 1) -> dict[str, Any]:
    ms = 1e3 * float(np.median(seconds)) / per
    return {"stage": name, "unit": unit, "median_ms": round(ms, 3), "per_s": round(1e3 / ms, 2)}


def _table(rows: list[dict[str, Any]], keys: list[str]) -> None:
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for r in rows:
        print("| " + " | ".join(str(r.get(k, "-")) for k in keys) + " |")


def stages(args: argparse.Namespace, texts: list[str]) -> list[dict[str, Any]]:
    """The per-stage table (see the module docstring)."""
    import gymnasium as gym

    import s2g_bench  # noqa: F401  (registers the envs)
    from s2g_bench.envs.oracle import oracle_action
    from s2g_bench.grasp.maps import maps_to_image_rects
    from s2g_bench.policies.batching import detect_batch
    from s2g_bench.sim.catalog import load_categories
    from s2g_bench.speech import acoustics, voices
    from s2g_bench.speech.asr import get_transcriber
    from s2g_bench.speech.whisper_encoder import get_encoder
    from s2g_bench.train.policy import load_teacher

    cats = load_categories()
    asrs = {name: get_transcriber(name, cats) for name in ("whisper", "pocketsphinx")}
    encoder, teacher = get_encoder(), load_teacher("teacher")
    noisy = [c for c in acoustics.CONDITIONS if c != "clean"]
    t: dict[str, list[float]] = {}
    clips = []
    for i, text in enumerate(texts):
        clip = clock(t, "tts", voices.synthesize, text, "joe", seed=i, use_cache=False)
        clips.append(clip)
        for cond in noisy:
            clock(t, f"acoustics {cond}", acoustics.apply_seeded, clip, cond, i)
        clock(t, "encoder", encoder, clip)
        if i < args.asr_clips:
            for name, asr in asrs.items():
                clock(t, f"asr {name}", asr.transcribe, clip)
    # The detector on images of real scenes, one command each (text tokens cached first).
    env = gym.make("S2G-SingleObject-v0", resolution=224, speech=False)
    env.reset(seed=10_000)  # warm-up: GL context, first compile
    images = []
    n = len(texts)
    for ep in range(max(n, args.episodes)):  # one scene per command: no image is shared
        obs, info = clock(t, "env reset", env.reset, seed=ep)
        images.append(obs["rgb"])
        if ep < args.episodes:
            clock(t, "env step", env.step, oracle_action(info))
    env.close()
    images = images[:n]
    teacher.text_tokens(texts)

    def one(image: np.ndarray, text: str) -> np.ndarray:
        feats = teacher.encode_image(torch.from_numpy(image).permute(2, 0, 1)[None])
        tokens, mask = teacher.text_tokens([text])
        return teacher.decode(feats, teacher.encode_cls(feats, tokens, mask)).numpy()

    def tokens_fn(pairs: list[int]) -> tuple[torch.Tensor, torch.Tensor]:
        return teacher.text_tokens([texts[p] for p in pairs], batched=True)

    teacher.text_tokens(texts)  # both text caches filled: the detector alone is timed
    teacher.text_tokens(texts, batched=True)
    with torch.no_grad():
        one(images[0], texts[0])  # warm-up: each call's first-shape costs
        detect_batch(teacher, images, tokens_fn, args.batch_size)
        for _ in range(args.rounds):
            single = []
            for image, text in zip(images, texts, strict=True):
                maps, seconds = timed(one, image, text)
                decoding = timed(maps_to_image_rects, maps, teacher.cfg)[1]
                t.setdefault("map decoding", []).append(decoding)
                single.append(seconds + decoding)
            t.setdefault("detector single", []).append(sum(single))
            clock(t, "detector batched", detect_batch, teacher, images, tokens_fn, args.batch_size)
    audio_s = np.mean([len(c) for c in clips]) / 16_000
    rows = [
        {
            **_row("speech synthesis (Piper joe)", "utterance", t["tts"]),
            "note": f"{audio_s:.2f} s audio",
        },
        *(_row(f"room acoustics ({c})", "clip", t[f"acoustics {c}"]) for c in noisy),
        *(_row(f"ASR {k}", "clip", t[f"asr {k}"]) for k in asrs),
        _row("Whisper encoder (real length + 1 s)", "clip", t["encoder"]),
        {
            **_row("detector: teacher forward, one at a time", "item", t["detector single"], n),
            "note": "incl. map decoding",
        },
        {
            **_row(
                f"detector: teacher forward, batches of {args.batch_size}",
                "item",
                t["detector batched"],
                n,
            ),
            "note": "incl. map decoding",
        },
        _row("map decoding (rectangles)", "item", t["map decoding"]),
        _row("physics: env step (one grasp attempt)", "attempt", t["env step"]),
        _row("rendering: env reset (scene + first image)", "episode", t["env reset"]),
    ]
    print(f"\n## Stages ({torch.get_num_threads()} torch threads, {n} commands)\n")
    _table(rows, ["stage", "unit", "median_ms", "per_s", "note"])
    return rows


def latency(args: argparse.Namespace, worker: Any, inputs: list[Any]) -> dict[str, Any]:
    """The direct-speech policy's latency per stage against its end-to-end ``act``."""
    from s2g_bench.policies.teacher_policies import image_batch

    policy = next(p for p in worker.policies if p.name == "speech2grasp")
    student, encoder = policy.student, policy._encoder()
    t: dict[str, list[float]] = {k: [] for k in ("encoder", "projector", "detector", "act")}

    def detector(image: torch.Tensor, projected: torch.Tensor) -> torch.Tensor:
        feats = student.encode_image(image)
        mask = torch.ones(projected.shape[:2], dtype=torch.bool)
        return student.decode(feats, student.encode_cls(feats, projected, mask))

    with torch.no_grad():
        for inp in inputs:
            inp = inp.visible_to("speech")
            tokens = clock(t, "encoder", encoder, inp.speech, inp.sample_rate)[None]
            projected = clock(t, "projector", student.project, tokens)
            clock(t, "detector", detector, image_batch(policy.name, inp.image), projected)
            clock(t, "act", policy.act, inp)
    med = {k: 1e3 * float(np.median(v)) for k, v in t.items()}
    total = med["encoder"] + med["projector"] + med["detector"]
    out = {f"{k}_ms": round(v, 3) for k, v in med.items()}
    out |= {"sum_ms": round(total, 3), "ratio": round(med["act"] / total, 3)}
    out["within_1.3x"] = out["ratio"] <= 1.3
    print(f"\n## speech2grasp latency per stage ({len(inputs)} items, medians, ms)\n")
    _table([out], list(out))
    return out


def detection(args: argparse.Namespace, worker: Any, pairs: list[tuple[int, Any]]) -> list[dict]:
    """Each policy's items per second, one at a time against batched, and their S / U / H."""
    from s2g_bench.bench.detection import CALL_PAIRS
    from s2g_bench.data.scoring import score_detections
    from s2g_bench.models.text_encoder import shared_text_encoder

    text = shared_text_encoder()
    n_conds = len(worker.suite.conditions)
    per_call = max(1, CALL_PAIRS * args.batch_size // n_conds) * n_conds  # pairs a call
    rows = []
    for policy in worker.policies:
        if not policy.batches:
            continue
        inps = [inp for _, inp in pairs]

        def single(p=policy, inps=inps):
            return [worker.act(p, x) for x in inps]

        def batched(p=policy, inps=inps):
            return [
                o
                for k in range(0, len(inps), per_call)
                for o in worker.act_batch(p, inps[k : k + per_call])
            ]

        times: dict[str, list[float]] = {"single": [], "batched": []}
        outs: dict[str, list] = {}
        for r in range(args.rounds):
            for name in ("single", "batched") if r % 2 == 0 else ("batched", "single"):
                policy.clear_caches()
                text.cache.clear()
                text.batched_cache.clear()
                outs[name], s = timed(single if name == "single" else batched)
                times[name].append(s)
        items = [i for i, _ in pairs]
        rects = {k: np.stack([o.rect for o in v]) for k, v in outs.items()}
        figs = {
            k: score_detections(v, worker.dataset, items)["aggregated"] for k, v in rects.items()
        }
        one, many = (len(pairs) / float(np.median(times[k])) for k in ("single", "batched"))
        same = all(
            figs["single"][f] == figs["batched"][f]
            for f in ("S", "U", "H")
            if figs["single"][f] == figs["single"][f]
        )
        rows.append(
            {
                "policy": policy.name,
                "pairs": len(pairs),
                "single_per_s": round(one, 2),
                "batched_per_s": round(many, 2),
                "ratio": round(many / one, 2),
                "S/U/H single": "/".join(f"{figs['single'][f]:.3f}" for f in ("S", "U", "H")),
                "S/U/H batched": "/".join(f"{figs['batched'][f]:.3f}" for f in ("S", "U", "H")),
                "identical": same,
                "max_rect_diff_px": float(np.abs(rects["single"] - rects["batched"]).max()),
            }
        )
        print(f"  {policy.name}: {rows[-1]['ratio']}x", flush=True)
    conds = ", ".join(c.name for c in worker.suite.conditions)
    print(f"\n## Detection throughput ((item, condition) pairs a second; conditions {conds})\n")
    _table(rows, list(rows[0]) if rows else ["policy"])
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2, help="torch (and ASR) threads")
    parser.add_argument("--sections", default="stages,latency,detection")
    parser.add_argument("--suite", default="paper", help="whose conditions detection uses")
    parser.add_argument("--policies", nargs="+", default=["text-oracle", *shipped_students()])
    parser.add_argument("--items", type=int, default=32, help="detection test items")
    parser.add_argument("--commands", type=int, default=24, help="commands for the stages")
    parser.add_argument("--asr-clips", type=int, default=8, help="clips each ASR transcribes")
    parser.add_argument("--episodes", type=int, default=6, help="env steps (grasp attempts)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--batch-size", type=int, default=16)
    parser.add_argument("--out", type=Path, help="write every figure as JSON here")
    args = parser.parse_args()
    os.environ["S2G_ASR_THREADS"] = str(args.threads)
    torch.set_num_threads(args.threads)
    sections = set(args.sections.split(","))
    started = time.perf_counter()
    result: dict[str, Any] = {"threads": args.threads, "cpu_count": os.cpu_count()}
    result["device"] = "cpu"
    if "stages" in sections:
        from s2g_bench.sim.catalog import load_categories
        from s2g_bench.speech.commands import sample_commands

        texts = [c.text for c in sample_commands(args.commands, 0, load_categories())]
        result["stages"] = stages(args, texts)
    if sections & {"latency", "detection"}:
        from s2g_bench.bench.detection import item_inputs
        from s2g_bench.bench.evaluate import resolve_dataset
        from s2g_bench.bench.runners import Unit, Worker
        from s2g_bench.bench.suites import load_suite

        names = [*args.policies, *(["speech2grasp"] if "latency" in sections else [])]
        names = list(dict.fromkeys(names))
        suite = load_suite(args.suite).override(
            policies=names, reruns=1, items=args.items, batch_size=args.batch_size
        )
        worker = Worker(suite, resolve_dataset(suite, progress=False), "/tmp")
        unit = Unit("detection", 0, tuple(range(args.items)))
        pairs = [(i, inp) for i in unit.items for _, inp, _ in item_inputs(worker, unit, i)]
        if "latency" in sections:
            firsts = [inp for i, inp in pairs[:: len(suite.conditions)]]
            result["latency"] = latency(args, worker, firsts)
        if "detection" in sections:
            worker.policies = [p for p in worker.policies if p.name in args.policies]
            result["detection"] = detection(args, worker, pairs)
    result["wall_s"] = round(time.perf_counter() - started, 1)
    print(f"\nwall time {result['wall_s']} s")
    if args.out:
        args.out.write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
