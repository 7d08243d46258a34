"""Detection: the rectangle metric on the dataset's test split, every policy on each item.

Item ``i`` is test sample ``i``: its image (with the condition's camera noise, drawn from
(scene seed, re-run) as ``eval-teacher`` and ``eval-student`` draw it), its instruction, and
its command spoken by the condition's voice in its room with a seed from (suite seed, re-run,
the sample's speech seed). Each rectangle is scored by
:func:`~s2g_bench.data.scoring.score_detections`, as ``eval-teacher`` and ``eval-student`` score
theirs (a miss is ``wrong_object`` when the rectangle would succeed on another object of the
scene, else ``missed``); its row adds the run's fields, the speech seed, the transcript and the
latencies.

Batches (``detection.batch_size`` > 1): a policy that overrides
:meth:`~s2g_bench.policies.base.GraspPolicy.act_batch` scores the unit's items in batches,
every condition of a few items in one call; the items with ``i % detection.latency_every ==
0`` are scored instead by one ``act`` call each under every condition, every policy in turn on
the same input, timed as before for the latency table. Which items are timed depends only on
the suite, and a batched policy's floats do not depend on the batch's other items, so the rows
are the same in any unit, worker or resumed run. A row says which path scored it
(``batched``), and ``amortized_latency_ms`` is the wall time of the call that scored it over
the items it scored (a batched row has no ``latency_ms`` or ``cls_latency_ms``);
:func:`~s2g_bench.bench.aggregate.throughput_stats` turns these into items per second. Policies that keep the default
``act_batch`` (the oracles, your own) are timed on every item.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any

import numpy as np

from s2g_bench.bench.runners import Unit, Worker, item_seed, ms
from s2g_bench.data.scoring import score_detections
from s2g_bench.policies.base import PolicyInput, PolicyOutput

CALL_PAIRS = 4  # a batched call holds up to CALL_PAIRS x batch_size (item, condition) pairs


def item_inputs(worker: Worker, unit: Unit, i: int) -> list[tuple[int, PolicyInput, int]]:
    """(condition index, input without the policy's seed, speech seed) of item ``i`` under
    every condition; camera levels share the speech."""
    from s2g_bench.sim.camera_noise import noise_rng, resolve_camera_noise

    ds, s = worker.dataset, worker.dataset.samples[i]
    clean = ds.rgb[s["scene"]]
    speech_seed = item_seed("speech", worker.suite.seed, unit.rerun, int(s["speech"]["seed"]))
    scene_seed = int(ds.scene_seeds[s["scene"]])
    heard: dict[tuple[str, str], np.ndarray | None] = {}
    out = []
    for c, cond in enumerate(worker.suite.conditions):
        noise = resolve_camera_noise(cond.camera)
        image = clean if noise is None else noise.apply(clean, noise_rng(scene_seed, unit.rerun))
        key = (cond.voice, cond.acoustic)
        if key not in heard:
            heard[key] = worker.speech(s["instruction"], cond, speech_seed)
        inp = PolicyInput(
            image=image,
            instruction=s["instruction"],
            speech=heard[key],
            gt_rects=ds.target_rects(i),
            gt_parts=tuple(ds.object_parts[s["scene"]][s["object"]]),
            target_part=s["target_part"],
        )
        out.append((c, inp, speech_seed))
    return out


def run_detection(worker: Worker, unit: Unit) -> list[dict[str, Any]]:
    """Rows of every (item, condition, policy) of a detection unit."""
    det, conds, seed = worker.suite.detection, worker.suite.conditions, worker.suite.seed
    done: dict[tuple[int, int, int], tuple[dict, PolicyOutput]] = {}

    def keep(i: int, c: int, p: int, speech_seed: int, out: PolicyOutput, **fields: Any) -> None:
        policy = worker.policies[p]
        run = {**worker.row("detection", policy, conds[c], unit.rerun), "seed": speech_seed}
        done[(i, c, p)] = ({**run, **fields}, out)

    per_call = max(1, CALL_PAIRS * det.batch_size // len(conds))  # items a batched call
    for start in range(0, len(unit.items), per_call):
        pairs = [
            (i, *x)
            for i in unit.items[start : start + per_call]
            for x in item_inputs(worker, unit, i)
        ]
        queued: dict[int, list[tuple[int, int, PolicyInput, int]]] = {}
        for i, c, inp, speech_seed in pairs:  # single calls, every policy in turn on one input
            for p, policy in enumerate(worker.policies):
                mine = replace(
                    inp, seed=item_seed("policy", seed, unit.rerun, i, conds[c].name, policy.name)
                )
                if det.batch_size > 1 and policy.batches and i % det.latency_every:
                    queued.setdefault(p, []).append((i, c, mine, speech_seed))
                    continue
                t0 = time.perf_counter()
                out = worker.act(policy, mine)
                wall = (time.perf_counter() - t0) * 1e3
                keep(i, c, p, speech_seed, out, batched=False, amortized_latency_ms=ms(wall))
        for p, todo in queued.items():  # the rest of the group, one call per policy
            t0 = time.perf_counter()
            outs = worker.act_batch(worker.policies[p], [x[2] for x in todo])
            share = (time.perf_counter() - t0) * 1e3 / len(todo)
            for (i, c, _, speech_seed), out in zip(todo, outs, strict=True):
                keep(i, c, p, speech_seed, out, batched=True, amortized_latency_ms=ms(share))
    order = [
        (i, c, p)
        for i in unit.items
        for c in range(len(conds))
        for p in range(len(worker.policies))
    ]
    if not order:
        return []
    runs = [done[k] for k in order]
    scored = score_detections(
        np.stack([out.rect for _, out in runs]), worker.dataset, [k[0] for k in order]
    )
    return [
        {
            **run,
            **row,
            "transcript": out.transcript,
            "cls_latency_ms": None if run["batched"] else ms(out.cls_ms),
            "latency_ms": None if run["batched"] else ms(out.grasp_ms),
        }
        for (run, out), row in zip(runs, scored["per_item"], strict=True)
    ]
