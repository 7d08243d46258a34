"""Detection: the rectangle metric on the dataset's test split, every policy on each item.

Item ``i`` is test sample ``i``: its image (with the condition's camera noise, drawn from
(scene seed, re-run) as ``eval-teacher`` and ``eval-student`` draw it), its instruction, and
its command spoken by the condition's voice in its room with a seed from (suite seed, re-run,
the sample's speech seed). Each rectangle is scored by
:func:`~s2g_bench.data.scoring.score_detections`, as ``eval-teacher`` and ``eval-student`` score
theirs (a miss is ``wrong_object`` when the rectangle would succeed on another object of the
scene, else ``missed``); its row adds the run's fields, the speech seed, the transcript and the
latencies.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from s2g_bench.bench.runners import Unit, Worker, item_seed, ms
from s2g_bench.data.scoring import score_detections
from s2g_bench.policies.base import PolicyInput


def run_detection(worker: Worker, unit: Unit) -> list[dict[str, Any]]:
    """Rows of every (item, condition, policy) of a detection unit."""
    from s2g_bench.sim.camera_noise import noise_rng, resolve_camera_noise

    ds, seed, runs = worker.dataset, worker.suite.seed, []
    for i in unit.items:
        s = ds.samples[i]
        clean = ds.rgb[s["scene"]]
        gts = ds.target_rects(i)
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
                run = {**worker.row("detection", policy, cond, unit.rerun), "seed": speech_seed}
                runs.append((i, run, out))
    if not runs:
        return []
    scored = score_detections(
        np.stack([out.rect for _, _, out in runs]), ds, [i for i, _, _ in runs]
    )
    return [
        {
            **run,
            **row,
            "transcript": out.transcript,
            "cls_latency_ms": ms(out.cls_ms),
            "latency_ms": ms(out.grasp_ms),
        }
        for (_, run, out), row in zip(runs, scored["per_item"], strict=True)
    ]
