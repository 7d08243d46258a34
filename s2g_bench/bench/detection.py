"""Detection: the rectangle metric on the dataset's test split, every policy on each item.

Item ``i`` is test sample ``i``: its image (with the condition's camera noise, drawn from
(scene seed, re-run) as ``eval-teacher`` and ``eval-student`` draw it), its instruction, and
its command spoken by the condition's voice in its room with a seed from (suite seed, re-run,
the sample's speech seed). A miss is ``wrong_object`` when the rectangle would succeed on
another object of the scene, else ``missed``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from s2g_bench.bench.runners import Unit, Worker, item_seed, ms
from s2g_bench.grasp.metrics import grasp_success
from s2g_bench.policies.base import PolicyInput


def run_detection(worker: Worker, unit: Unit) -> list[dict[str, Any]]:
    """Rows of every (item, condition, policy) of a detection unit."""
    from s2g_bench.sim.camera_noise import noise_rng, resolve_camera_noise

    ds, seed, rows = worker.dataset, worker.suite.seed, []
    for i in unit.items:
        s = ds.samples[i]
        clean = ds.rgb[s["scene"]]
        gts = ds.target_rects(i)
        others = [r for k, r in enumerate(ds.object_rects[s["scene"]]) if k != s["object"]]
        speech_seed = item_seed("speech", seed, unit.rerun, int(s["speech"]["seed"]))
        scene_seed = int(ds.scene_seeds[s["scene"]])
        heard: dict[tuple[str, str], np.ndarray | None] = {}
        for cond in worker.suite.conditions:
            noise = resolve_camera_noise(cond.camera)
            image = (
                clean if noise is None else noise.apply(clean, noise_rng(scene_seed, unit.rerun))
            )
            key = (cond.voice, cond.acoustic)  # camera levels share the speech
            if key not in heard:
                heard[key] = worker.speech(s["instruction"], cond, speech_seed)
            for policy in worker.policies:
                inp = PolicyInput(
                    image=image,
                    instruction=s["instruction"],
                    speech=heard[key],
                    gt_rects=gts,
                    gt_parts=tuple(ds.object_parts[s["scene"]][s["object"]]),
                    target_part=s["target_part"],
                    seed=item_seed("policy", seed, unit.rerun, i, cond.name, policy.name),
                )
                out = worker.act(policy, inp)
                ok = grasp_success(out.rect, gts)
                wrong = not ok and any(grasp_success(out.rect, r) for r in others if len(r))
                rows.append(
                    {
                        **worker.row("detection", policy, cond, unit.rerun),
                        "item": i,
                        "seed": speech_seed,
                        "scene_seed": scene_seed,
                        "target": s["target"],
                        "target_part": s["target_part"],
                        "category_split": s["category_split"],
                        "instruction": s["instruction"],
                        "transcript": out.transcript,
                        "rect": [round(float(v), 3) for v in out.rect],
                        "success": bool(ok),
                        "failure_reason": "" if ok else ("wrong_object" if wrong else "missed"),
                        "cls_latency_ms": ms(out.cls_ms),
                        "latency_ms": ms(out.grasp_ms),
                    }
                )
    return rows
