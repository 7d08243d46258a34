"""Execution: each policy grasps physically in the env, episode by episode.

Episode ``e`` of a suite with n object splits is number ``e // n`` of split ``e % n``; its env
seed comes from (suite seed, re-run, split, number), so every policy and condition meets the
same scene. Every policy resets the env to that seed and acts until the episode ends: one
attempt in ``S2G-SingleObject-v0``; in ``S2G-MultiObject-v0`` the paper's protocol by default
(``execution.order = "any"``): the command is spoken once, every step hands each policy that
same utterance (speech policies the clip, text policies the text, cascades the clip, which
they transcribe once and reuse), and inference repeats after each grasp until every named
object is held or the attempts (one per target, plus one) run out. ``step`` tells a policy how
many of the command's objects it holds so far, which a robot knows from its hand (a text
policy reads that target from the command: :func:`~s2g_bench.policies.teacher_policies.sub_command`).

A multi-object row scores both rules: ``success`` under the suite's ``order`` and
``success_strict``, every target in the spoken order with no miss (what ``order = "strict"``
would have scored: the two rules show the same observations up to their first difference).
``execution.speech_segments = "oracle"`` instead hands speech policies a clip of the next
target's command alone ("grasp the bottle"), segmented from the true text: an analysis option,
never the default. The row's latency is the first step's (the one that hears the command
first).

A condition's ``task`` picks the env (:meth:`~s2g_bench.bench.suites.ExecutionConfig.env_for`);
the envs are made once per worker and closed with it.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from typing import Any

import numpy as np

from s2g_bench.bench.runners import Unit, Worker, item_seed, ms
from s2g_bench.bench.suites import Condition
from s2g_bench.policies.base import GraspPolicy, PolicyInput, PolicyOutput

Clip = Callable[[int], "np.ndarray | None"]  # the speech a policy hears, by targets held

_ENVS: weakref.WeakKeyDictionary[Worker, dict[tuple, Any]] = weakref.WeakKeyDictionary()


def run_execution(worker: Worker, unit: Unit) -> list[dict[str, Any]]:
    """Rows of every (episode, condition, policy) of an execution unit."""
    suite = worker.suite
    splits = suite.execution.object_splits
    rows = []
    for e in unit.items:
        split = splits[e % len(splits)]
        env_seed = item_seed("episode", suite.seed, unit.rerun, split, e // len(splits))
        for cond in suite.conditions:
            env = _env(worker, cond, split)
            clips: dict[int, np.ndarray | None] = {}  # shared by the policies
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


def _env(worker: Worker, cond: Condition, split: str) -> Any:
    """The env of a condition's task, camera noise and object split, made once per worker."""
    envs = _ENVS.get(worker)
    if envs is None:
        envs = _ENVS[worker] = {}
        weakref.finalize(worker, _close, envs)
    ex = worker.suite.execution
    env_id, kwargs = ex.env_for(cond.task)
    key = (env_id, cond.camera, split)
    if key not in envs:
        import gymnasium as gym

        import s2g_bench  # noqa: F401  (registers the envs)

        envs[key] = gym.make(
            env_id,
            resolution=ex.resolution,
            camera_noise=cond.camera,
            object_split=split,
            speech=False,  # synthesized here, once per episode and condition
            **kwargs,
        )
    return envs[key]


def _close(envs: dict[tuple, Any]) -> None:
    for env in envs.values():
        env.close()
    envs.clear()


def _category_split(object_split: str, targets: str) -> str:
    """``seen`` / ``unseen`` for an episode (``mixed`` when a sequence holds both)."""
    if object_split != "all":
        return object_split
    from s2g_bench.sim.objects import category_info

    splits = {category_info(t).split for t in targets.split(",")}
    return splits.pop() if len(splits) == 1 else "mixed"


def _clips(worker: Worker, clips: dict, instruction: str, cond: Condition, info: dict) -> Clip:
    """``clip(held)``: what a speech policy hears when it holds ``held`` of the targets.

    By default the one utterance of the whole command, whatever ``held`` is. With
    ``execution.speech_segments = "oracle"`` a sequence is spoken one target at a time
    ("grasp the bear", then "grasp the bottle"), each clip made once per episode.
    """
    from s2g_bench.policies.teacher_policies import sub_command

    segments = "targets" in info and worker.suite.execution.speech_segments == "oracle"
    seed0 = int(info["speech_seed"])

    def clip(held: int) -> np.ndarray | None:
        k = held if segments else 0
        if k not in clips:
            text = sub_command(instruction, k) if segments else instruction
            seed = seed0 if k == 0 else item_seed("step", seed0, k)
            clips[k] = worker.speech(text, cond, seed)
        return clips[k]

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
    reasons: list[str] = []
    grasped: list[str] = []  # per attempt: the category it held, "" on a miss
    step, done = 0, False
    instruction = obs["instruction"]
    targets = list(info.get("targets", [info["target"]]))
    while not done:
        held = len(info.get("held", ()))  # the command's objects held so far
        inp = PolicyInput(
            image=obs["rgb"],
            instruction=instruction,
            speech=clip(held),
            gt_rects=info["target_grasps"][: info["target_grasps_count"]],
            gt_parts=tuple(info["target_grasp_parts"]),
            target_part=info["target_part"],
            step=held,
            seed=item_seed("policy", worker.suite.seed, *key, policy.name, step),
        )
        outs.append(worker.act(policy, inp))
        if recorder is not None:
            recorder.log_policy(policy.name, outs[-1])
        obs, _, terminated, truncated, info = env.step(outs[-1].rect)
        reasons.append(info["failure_reason"] or "")
        grasped.append("" if info["failure_reason"] else info["target"])
        step, done = step + 1, terminated or truncated
    success = bool(info.get("episode_success", info["success"]))
    in_order = 0  # leading attempts that held the targets in the spoken order
    while in_order < min(len(grasped), len(targets)) and grasped[in_order] == targets[in_order]:
        in_order += 1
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
        **(
            {
                "order": info["order"],
                "held": ",".join(info["held"]),
                "success_strict": bool(info["episode_success_strict"]),
                "steps_succeeded_strict": in_order,
            }
            if "targets" in info
            else {}
        ),
    }
