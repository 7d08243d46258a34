"""Running one unit of a suite: detection items or execution episodes, every policy on each.

A :class:`Unit` is the grain handed to a worker. Within it, each item is shown to every policy
of the suite in turn under every condition, with the speech synthesized once per (item,
condition, re-run) and shared, so the policies are timed side by side; each policy is handed
only what its modality may see (text, speech or, for oracles, the ground truth: see
:meth:`~s2g_bench.policies.base.PolicyInput.visible_to`). All randomness comes
from :func:`item_seed` of (suite seed, re-run, item, ...), never from the order of calls, so a
unit gives the same rows in any process (``--workers 1`` or 2). The policies' networks run on
the suite's ``device`` (:mod:`s2g_bench.device`), and a batched policy on chunks of the
suite's ``detection.batch_size``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from s2g_bench.bench.suites import Condition, Suite
from s2g_bench.envs.actions import NO_GRASP
from s2g_bench.errors import ConfigError
from s2g_bench.policies.base import GraspPolicy, PolicyInput, PolicyOutput
from s2g_bench.seeding import stable_seed


@dataclass(frozen=True)
class Unit:
    """A slice of a suite's work.

    Attributes:
        kind: ``"detection"`` or ``"execution"``.
        rerun: Re-run index, 0..R-1.
        items: Detection: test-sample indices; execution: episode indices (episode ``e`` is
            number ``e // n`` of object split ``e % n``, for n splits).
        record: Execution episodes of this unit to record to Rerun.
    """

    kind: str
    rerun: int
    items: tuple[int, ...]
    record: tuple[int, ...] = ()


def item_seed(*parts: Any) -> int:
    """A 31-bit seed from the parts (suite seed, re-run, item, ...): order-independent."""
    return stable_seed("s2g-eval", *parts) % 2**31


def ms(x: float | None, nd: int = 3) -> float | None:
    """Rounded milliseconds, or None."""
    return None if x is None else round(float(x), nd)


class Worker:
    """What one process holds for a suite: its policies, the dataset, envs and speech.

    Args:
        suite: The resolved suite.
        dataset: Test-split dataset folder (detection), or None.
        out: The run's output folder (recordings go under ``out/recordings``).
    """

    def __init__(self, suite: Suite, dataset: str | None, out: str) -> None:
        from s2g_bench.device import resolve_device
        from s2g_bench.policies.registry import load_policy

        self.suite, self.out = suite, Path(out)
        self.device = resolve_device(suite.device)
        self.policies: list[GraspPolicy] = [load_policy(n) for n in suite.policies]
        for policy in self.policies:
            policy.to(self.device)
            policy.batch_size = suite.detection.batch_size
        self.listens = any(p.modality == "speech" for p in self.policies)
        self._dataset_root = dataset
        self._dataset: Any = None
        self._envs: dict[tuple[str, str], Any] = {}
        self._warm_up()

    def _warm_up(self) -> None:
        text = "grasp the mug by its handle"
        speech = self.speech(text, Condition("joe"), 0)
        inp = PolicyInput(
            np.full((224, 224, 3), 128, np.uint8),
            text,
            speech,
            gt_rects=np.array([[112, 112, 0, 20, 10]], np.float32),
        )
        for policy in self.policies:
            policy.warm_up(inp.visible_to(policy.modality))

    @property
    def dataset(self):
        """The test split's first ``detection.items`` samples, loaded on first use."""
        if self._dataset is None:
            from s2g_bench.data.dataset import GraspDataset

            limit = self.suite.detection.items
            self._dataset = GraspDataset(self._dataset_root, "test", limit=limit)
        return self._dataset

    def speech(self, text: str, cond: Condition, seed: int) -> np.ndarray | None:
        """The spoken command (N,) float32 at 16 kHz, or None when no policy listens."""
        if not self.listens:
            return None
        from s2g_bench.speech.speak import speak_command

        wave, _ = speak_command(text, cond.voice, cond.acoustic, seed)
        return wave

    def act(self, policy: GraspPolicy, inp: PolicyInput) -> PolicyOutput:
        """``policy.act`` on what its modality may see (:meth:`PolicyInput.visible_to`), with
        a non-finite rectangle replaced by one outside the image."""
        return _finite(policy.act(inp.visible_to(policy.modality)))

    def act_batch(self, policy: GraspPolicy, inps: list[PolicyInput]) -> list[PolicyOutput]:
        """:meth:`act` for several inputs in one ``policy.act_batch`` call."""
        outs = policy.act_batch([inp.visible_to(policy.modality) for inp in inps])
        if len(outs) != len(inps):
            raise ConfigError(
                f"policy {policy.name!r}: act_batch gave {len(outs)} outputs for {len(inps)} inputs"
            )
        return [_finite(out) for out in outs]

    def row(self, kind: str, policy: GraspPolicy, cond: Condition, rerun: int) -> dict:
        """The identifying fields every per-episode row starts with."""
        return {
            "suite": self.suite.name,
            "metric": kind,
            "policy": policy.name,
            "condition": cond.name,
            "voice": cond.voice,
            "acoustic": cond.acoustic,
            "camera": cond.camera,
            "rerun": rerun,
        }

    def env(self, camera: str, split: str):
        """The suite's env for a camera noise level and object split, made once per process."""
        key = (camera, split)
        if key not in self._envs:
            import gymnasium as gym

            import s2g_bench  # noqa: F401  (registers the envs)

            ex = self.suite.execution
            self._envs[key] = gym.make(
                ex.env,
                resolution=ex.resolution,
                camera_noise=camera,
                object_split=split,
                speech=False,  # synthesized here, once per episode and condition
            )
        return self._envs[key]

    def run(self, unit: Unit) -> list[dict[str, Any]]:
        """The rows of one unit (see :mod:`~s2g_bench.bench.detection` and ``execution``)."""
        if unit.kind == "detection":
            from s2g_bench.bench.detection import run_detection

            return run_detection(self, unit)
        from s2g_bench.bench.execution import run_execution

        return run_execution(self, unit)

    def close(self) -> None:
        for env in self._envs.values():
            env.close()
        for p in self.policies:
            p.close()


def _finite(out: PolicyOutput) -> PolicyOutput:
    """``out``, or, for a non-finite rectangle (the env would reject it), ``NO_GRASP``, scored
    as a miss."""
    if np.all(np.isfinite(out.rect)):
        return out
    return PolicyOutput(NO_GRASP.copy(), None, out.transcript, out.cls_ms, out.grasp_ms)
