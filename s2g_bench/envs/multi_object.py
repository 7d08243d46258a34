"""``S2G-MultiObject-v0``: grasp two or three named objects in the order a command gives."""

from __future__ import annotations

from typing import Any

import numpy as np

from s2g_bench.envs.base import TabletopGraspEnv
from s2g_bench.envs.instructions import sequence_instruction
from s2g_bench.sim.grasp_exec import GraspOutcome
from s2g_bench.sim.layout import Layout


class MultiObjectEnv(TabletopGraspEnv):
    """A humanoid grasps a sequence of objects ("grasp the bear then the bottle").

    ## Description
    As ``S2G-SingleObject-v0``, with 3-6 objects on the table and a command naming 2-3 of them
    in order. Each step is one grasp attempt at the current target. A target that is held is
    taken off the table (placed on the floor out of view) and the robot returns home before the
    next observation.

    ## Action Space
    As ``S2G-SingleObject-v0``: ``Box(5,)`` float32 ``[cx, cy, angle, width, height]``, one
    rectangle for the current target, checked the same way.

    ## Observation Space
    As ``S2G-SingleObject-v0`` (``rgb``, ``depth``, ``intrinsics``, ``instruction``, and with
    speech ``speech``, ``speech_length``); ``instruction`` names the whole sequence.

    ## Rewards
    1.0 for each step whose attempt succeeds (as in the single-object env, for the current
    target), 0.0 otherwise.

    ## Starting State / Randomizations
    Those of the single-object env, plus the number of targets (2 or 3) and their order.

    ## Episode End
    The episode terminates at the first failed step or when every target is held in order.
    ``step`` after that raises ``ResetNeededError``, as in the single-object env.

    ## Info
    The single-object env's keys, for the current target, plus ``targets`` (categories in
    order), ``target_index``, ``per_target`` (each attempted target's result) and
    ``episode_success`` (True only when every target was held in order).

    ## Arguments
    As ``S2G-SingleObject-v0``; ``num_objects`` defaults to ``[3, 6]`` and its minimum must be
    at least 3.

    ## Version History
    * v0: initial version; as ``S2G-SingleObject-v0``'s, and ``step`` after the episode ended
      now raises (it used to go on stepping and paying rewards).
    """

    min_objects = 3

    def _default_kwargs(self) -> dict:
        return {"num_objects": (3, 6)}

    def _num_targets(self, rng: np.random.Generator) -> int:
        return 3

    def _sample_task(self, layout: Layout, rng: np.random.Generator) -> None:
        named = list(layout.objects)
        count = int(rng.integers(2, min(3, len(named)) + 1))
        visible = [o for o in named if self._gt_of(o.name).rects.shape[0]]
        pool = visible if len(visible) >= count else named
        order = rng.permutation(len(pool))[:count]
        chosen = [pool[i] for i in order]
        self.targets = tuple(o.name for o in chosen)
        self.target_parts = tuple(o.instance.grasps[0].part for o in chosen)
        self.instruction = sequence_instruction(
            [o.category for o in chosen], rng, self.config.phrasing
        )

    def _advance(self, outcome: GraspOutcome) -> bool:
        if outcome.success:
            self.world.park(self.targets[self.step_index], self.step_index)
        self.step_index += 1
        return (not outcome.success) or self.step_index >= len(self.targets)

    def _get_info(self) -> dict[str, Any]:
        info = super()._get_info()
        info["targets"] = [self._category(t) for t in self.targets]
        info["target_index"] = min(self.step_index, len(self.targets) - 1)
        info["per_target"] = list(self.results)
        info["episode_success"] = len(self.results) == len(self.targets) and all(
            r["success"] for r in self.results
        )
        return info
