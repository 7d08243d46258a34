"""Phrasing robustness: detection H on the grammar's train phrasing against everyday phrasing.

    python benchmarks/phrasing_gap.py --data /tmp/w/ds-test --items 200
    python benchmarks/phrasing_gap.py --policies speech2grasp whisper-cascade --voice pico_gb

For each of the first ``--items`` test samples, the same target (and part) is said twice: with
the dataset's own instruction (the grammar's ``train`` templates) and with an ``everyday``
command the grammar does not generate ("could you please hand me the mug", "um, the banana,
grab it"; :func:`~s2g_bench.speech.commands.rephrase`, drawn from the sample's speech seed).
Both are spoken by ``--voice`` in ``--condition`` with the sample's speech seed, and each
policy sees the clip (speech policies) or the text (text policies) with the clean image, as
the benchmark's detection metric does; the rectangles are scored by
:func:`~s2g_bench.data.scoring.score_detections`. Prints S / U / H per policy and phrasing, and
writes them with every rectangle's outcome to ``--out``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from tqdm import tqdm

from s2g_bench.data.dataset import GraspDataset
from s2g_bench.data.scoring import score_detections
from s2g_bench.policies.base import PolicyInput
from s2g_bench.policies.registry import load_policy
from s2g_bench.seeding import stable_seed
from s2g_bench.sim.catalog import load_categories
from s2g_bench.speech.commands import Target, rephrase
from s2g_bench.speech.speak import speak_command


def everyday_text(sample: dict, categories: list) -> str:
    """The sample's target said in an everyday phrasing, drawn from its speech seed."""
    rng = np.random.default_rng(stable_seed("everyday", int(sample["speech"]["seed"])))
    target = Target(sample["target"], sample["target_part"] or None)
    return rephrase([target], categories, rng, "everyday")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", required=True)
    parser.add_argument("--items", type=int, default=200)
    parser.add_argument("--policies", nargs="+", default=["speech2grasp", "whisper-cascade"])
    parser.add_argument("--voice", default="joe")
    parser.add_argument("--condition", default="clean")
    parser.add_argument("--out", type=Path, default=Path("phrasing_gap.json"))
    args = parser.parse_args()

    categories = list(load_categories())
    ds = GraspDataset(args.data, "test", limit=args.items)
    texts = {
        "train": [s["instruction"] for s in ds.samples],
        "everyday": [everyday_text(s, categories) for s in ds.samples],
    }
    policies = [load_policy(name) for name in args.policies]
    result: dict = {"items": len(ds), "voice": args.voice, "condition": args.condition}
    result["examples"] = [
        {"train": a, "everyday": b}
        for a, b in zip(texts["train"][:8], texts["everyday"][:8], strict=True)
    ]
    for phrasing, said in texts.items():
        rects: dict[str, list[np.ndarray]] = {p.name: [] for p in policies}
        transcripts: dict[str, list[str | None]] = {p.name: [] for p in policies}
        for i, s in enumerate(tqdm(ds.samples, desc=phrasing, mininterval=10)):
            wave, rate = speak_command(said[i], args.voice, args.condition, s["speech"]["seed"])
            full = PolicyInput(
                image=ds.rgb[s["scene"]],
                instruction=said[i],
                speech=wave,
                sample_rate=rate,
                gt_rects=ds.target_rects(i),
                gt_parts=tuple(ds.object_parts[s["scene"]][s["object"]]),
                target_part=s["target_part"],
                seed=stable_seed("policy", i),
            )
            for p in policies:
                out = p.act(full.visible_to(p.modality))
                rects[p.name].append(out.rect)
                transcripts[p.name].append(out.transcript)
        for p in policies:
            scored = score_detections(np.stack(rects[p.name]), ds)
            agg = scored["aggregated"]
            result.setdefault(p.name, {})[phrasing] = {
                **agg,
                "success_per_item": [bool(r["success"]) for r in scored["per_item"]],
                "transcripts": transcripts[p.name][:20],
            }
            print(f"{p.name:22s} {phrasing:9s} S {agg['S']:.3f} U {agg['U']:.3f} H {agg['H']:.3f}")
    args.out.write_text(json.dumps(result, indent=1, default=float) + "\n")


if __name__ == "__main__":
    main()
