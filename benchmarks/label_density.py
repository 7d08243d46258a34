"""Whether the rectangle metric's misses are physical misses: grasps between the annotations,
and a policy's own grasps, executed on the humanoid.

    python benchmarks/label_density.py --episodes 200
    python benchmarks/label_density.py --episodes 200 --policy text-oracle

An object's grasp annotations are a few proposals per part: evenly spaced along a handle or body
(``Builder.grasps_along``, all closing across the segment) or around a rim, a roll or a ring
(``Builder.grasps_around``, closing radially, at a phase drawn per instance). A top-1 rectangle
matches when its IoU with one of them exceeds 0.25 and its angle is within 30 degrees, so a grasp
on the part between two proposals can fail the metric. This script asks the physics.

Default mode, one object a scene (``S2G-SingleObject-v0``, ``num_objects`` 1, no speech): for
every part of the target whose proposals lie along a segment or around a ring
(:func:`~s2g_bench.data.label_completion.part_kind`) it executes each proposal and the grasp
midway between each two neighbours (``complete_part`` with ``steps`` 2: the point of a gap
furthest from both proposals), each from a fresh reset of the same seed, and scores the midway
grasps by the metric against all of the target's rectangles. Parts of neither kind (fewer than
three proposals, or several angles about one centre) are counted and skipped. Nothing is fitted
to the outcome.

``--policy NAME``: in the env's own scenes (1 to 6 objects) the policy's top-1 rectangle on the
true text, scored by the metric against the target's rectangles, as they are and completed
(``complete_labels``), and executed: how often the verdicts agree.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter, defaultdict

import gymnasium as gym
import numpy as np
from tqdm import tqdm

import s2g_bench  # noqa: F401
from s2g_bench.data.label_completion import complete_labels, complete_part
from s2g_bench.grasp.metrics import grasp_success
from s2g_bench.policies.base import PolicyInput


def _execute(env, seed: int, rect: np.ndarray) -> bool:
    """Physical success of ``rect`` in the scene of ``seed``, from a fresh reset."""
    env.reset(seed=seed)
    return bool(env.step(np.asarray(rect, np.float32))[4]["success"])


def label_mode(split: str, episodes: int, seed: int) -> dict:
    """Physical success of the annotations and of the grasps midway between them."""
    env = gym.make("S2G-SingleObject-v0", speech=False, object_split=split, num_objects=(1, 1))
    rows: dict = defaultdict(Counter)
    skipped = Counter()
    try:
        for ep in tqdm(range(episodes), desc=f"labels {split}"):
            s = seed + ep
            _, info = env.reset(seed=s)
            rects = np.asarray(info["target_grasps"], np.float64)
            parts = np.asarray(info["target_grasp_parts"])
            for part in sorted(set(parts.tolist())):
                own = rects[parts == part]
                kind, mids = complete_part(own, steps=2)
                if kind == "other":
                    skipped["under three proposals" if len(own) < 3 else "neither kind"] += 1
                    continue
                row = rows[(info["target"], part, kind)]
                row["annotated"] += len(own)
                row["annotated_ok"] += sum(_execute(env, s, r) for r in own)
                for m in mids:
                    ok, metric = _execute(env, s, m), grasp_success(m, rects)
                    row["between"] += 1
                    row["between_ok"] += ok
                    row["between_metric_ok"] += metric
                    row["between_rejected"] += not metric
                    row["between_rejected_ok"] += ok and not metric
    finally:
        env.close()
    return {"rows": rows, "skipped": dict(skipped)}


def policy_mode(name: str, split: str, episodes: int, seed: int) -> dict:
    """The metric's verdicts (annotated and completed labels) against the physics'."""
    from s2g_bench.policies.registry import load_policy

    policy = load_policy(name)
    env = gym.make("S2G-SingleObject-v0", speech=False, object_split=split)
    table = Counter()
    try:
        for ep in tqdm(range(episodes), desc=f"{name} {split}"):
            obs, info = env.reset(seed=seed + ep)
            rect = policy.act(PolicyInput(image=obs["rgb"], instruction=obs["instruction"])).rect
            rects = info["target_grasps"]
            dense, _ = complete_labels(rects, list(info["target_grasp_parts"]))
            step = env.step(rect)[4]
            physics = "ok" if step["success"] else "miss"
            for labels, gts in (("annotated", rects), ("completed", dense)):
                metric = "ok" if grasp_success(rect, gts) else "miss"
                table[f"{labels}: metric {metric}, physics {physics}"] += 1
            table["physics ok"] += step["success"]
            table[f"failure: {step['failure_reason'] or 'none'}"] += 1
    finally:
        env.close()
    return {"episodes": episodes, **dict(sorted(table.items()))}


def _summary(rows: dict) -> dict:
    """Rates by kind of part, from the per-(category, part, kind) counts."""
    by_kind: dict = defaultdict(Counter)
    for (_, _, kind), row in rows.items():
        by_kind[kind].update(row)
    return {
        kind: {
            "annotated": r["annotated"],
            "annotated_physics": r["annotated_ok"] / max(r["annotated"], 1),
            "between": r["between"],
            "between_physics": r["between_ok"] / max(r["between"], 1),
            "between_metric": r["between_metric_ok"] / max(r["between"], 1),
            "rejected_by_metric": r["between_rejected"],
            "rejected_physics": r["between_rejected_ok"] / max(r["between_rejected"], 1),
        }
        for kind, r in sorted(by_kind.items())
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200, help="a split")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--splits", nargs="+", default=["seen", "unseen"])
    ap.add_argument("--policy", default=None, help="score this policy's grasps instead")
    ap.add_argument("--by-part", action="store_true", help="add the rows per category and part")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    result: dict = {"episodes": args.episodes, "seed": args.seed}
    for split in args.splits:
        if args.policy:
            result[split] = policy_mode(args.policy, split, args.episodes, args.seed)
            continue
        found = label_mode(split, args.episodes, args.seed)
        result[split] = {"by_kind": _summary(found["rows"]), "skipped": found["skipped"]}
        if args.by_part:
            result[split]["by_part"] = {
                f"{c}/{p}/{k}": dict(r) for (c, p, k), r in sorted(found["rows"].items())
            }
    text = json.dumps(result, indent=2)
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
