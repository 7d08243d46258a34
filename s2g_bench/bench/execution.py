"""Execution: each policy grasps physically in the env, episode by episode.

Episode ``e`` of a suite with n object splits is number ``e // n`` of split ``e % n``; its env
seed comes from (suite seed, re-run, split, number), so every policy and condition meets the
same scene. Every policy resets the env to that seed and acts until the episode ends: one
attempt in ``S2G-SingleObject-v0``, one per target in ``S2G-MultiObject-v0``, whose episode
succeeds only when every target is held in order. The row's latency is the first step's (the
one that hears the command first).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from s2g_bench.bench.runners import Unit, Worker, item_seed, ms
from s2g_bench.bench.suites import Condition
from s2g_bench.policies.base import GraspPolicy, PolicyInput, PolicyOutput

Clip = Callable[[int], "np.ndarray | None"]


def run_execution(worker: Worker, unit: Unit) -> list[dict[str, Any]]:
    """Rows of every (episode, condition, policy) of an execution unit."""
    suite = worker.suite
    splits = suite.execution.object_splits
    rows = []
    for e in unit.items:
        split = splits[e % len(splits)]
        env_seed = item_seed("episode", suite.seed, unit.rerun, split, e // len(splits))
        for cond in suite.conditions:
            env = worker.env(cond.camera, split)
            clips: dict[int, np.ndarray | None] = {}  # by step, shared by the policies
            for policy in worker.policies:
                recorder = None
                if e in unit.record:
                    from s2g_bench.bench.recording import PolicyRecorder

                    folder = worker.out / "recordings" / policy.name / cond.name.replace("/", "_")
                    recorder = PolicyRecorder(env, folder, e)
                try:
                    obs, info = (recorder or env).reset(seed=env_seed)
                    clip = _clips(worker, clips, obs["instruction"], cond, info)
                    key = (unit.rerun, e, cond.name)
                    row = _episode(worker, recorder or env, policy, obs, info, clip, key, recorder)
                finally:
                    if recorder is not None:
                        recorder.release()
                rows.append(
                    {
                        **worker.row("execution", policy, cond, unit.rerun),
                        "item": e,
                        "seed": env_seed,
                        "object_split": split,
                        "speech_seed": int(info["speech_seed"]),
                        **row,
                        "category_split": _category_split(split, row["target"]),
                    }
                )
    return rows


def _category_split(object_split: str, targets: str) -> str:
    """``seen`` / ``unseen`` for an episode (``mixed`` when a sequence holds both)."""
    if object_split != "all":
        return object_split
    from s2g_bench.sim.objects import category_info

    splits = {category_info(t).split for t in targets.split(",")}
    return splits.pop() if len(splits) == 1 else "mixed"


def _clips(worker: Worker, clips: dict, instruction: str, cond: Condition, info: dict) -> Clip:
    """``clip(step)``: the spoken command of target ``step``, made once per episode.

    A sequence is spoken one target at a time ("grasp the bear", then "grasp the bottle"), so
    that every policy hears the current target's command: a student cannot split a waveform at
    "then" the way a cascade splits its transcript.
    """
    from s2g_bench.policies.teacher_policies import sub_command

    multi = "targets" in info
    seed0 = int(info["speech_seed"])

    def clip(step: int) -> np.ndarray | None:
        if step not in clips:
            text = sub_command(instruction, step) if multi else instruction
            seed = seed0 if step == 0 else item_seed("step", seed0, step)
            clips[step] = worker.speech(text, cond, seed)
        return clips[step]

    return clip


def _episode(
    worker: Worker,
    env: Any,
    policy: GraspPolicy,
    obs: dict,
    info: dict,
    clip: Clip,
    key: tuple,
    recorder: Any,
) -> dict[str, Any]:
    """Runs one episode of ``policy`` from a reset; the row's outcome fields."""
    outs: list[PolicyOutput] = []
    reasons, step, done = [], 0, False
    instruction = obs["instruction"]
    targets = list(info.get("targets", [info["target"]]))
    while not done:
        inp = PolicyInput(
            image=obs["rgb"],
            instruction=instruction,
            speech=clip(step),
            gt_rects=info["target_grasps"][: info["target_grasps_count"]],
            gt_parts=tuple(info["target_grasp_parts"]),
            target_part=info["target_part"],
            step=step,
            seed=item_seed("policy", worker.suite.seed, *key, policy.name, step),
        )
        outs.append(worker.act(policy, inp))
        if recorder is not None:
            recorder.log_policy(policy.name, outs[-1])
        obs, _, terminated, truncated, info = env.step(outs[-1].rect)
        reasons.append(info["failure_reason"] or "")
        step, done = step + 1, terminated or truncated
    success = bool(info.get("episode_success", info["success"]))
    return {
        "target": ",".join(targets),
        "instruction": instruction,
        "transcript": outs[0].transcript,
        "step_transcripts": [o.transcript for o in outs],
        "steps": step,
        "steps_succeeded": sum(not r for r in reasons),
        "rect": [[round(float(v), 3) for v in o.rect] for o in outs],
        "success": success,
        "failure_reason": "" if success else next((r for r in reasons if r), "incomplete"),
        "cls_latency_ms": ms(outs[0].cls_ms),
        "latency_ms": ms(outs[0].grasp_ms),
    }
