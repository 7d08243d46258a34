"""``S2G-MultiObject-v0``: grasp the two or three objects a command names, in order or in any."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from s2g_bench.envs.base import TabletopGraspEnv
from s2g_bench.envs.config import _is_int
from s2g_bench.envs.instructions import sequence_instruction
from s2g_bench.errors import ConfigError
from s2g_bench.sim.grasp_exec import GraspOutcome
from s2g_bench.sim.layout import Layout

ORDERS = ("strict", "any")
TARGET_COUNTS = (2, 3)  # the fewest and most objects a sequence command names


class MultiObjectEnv(TabletopGraspEnv):
    """A humanoid grasps the objects a sequence command names ("grasp the bear then the bottle").

    ## Description
    As ``S2G-SingleObject-v0``, with 3-6 objects on the table and a command naming 2-3 of them
    in order. Each step is one grasp attempt. An object that is held is taken off the table
    (placed on the floor out of view) and the robot returns home before the next observation.
    Two rules (``order``):

    * ``"strict"`` (the default, v0's rule): each step attempts the next target in the spoken
      order; the episode ends at the first failed step.
    * ``"any"`` (the paper's real-robot protocol: it executes its most confident grasp and
      repeats inference until every object is grasped): a step that holds any named object not
      yet held succeeds; holding an object the command does not name, or nothing, is a failed
      attempt, and the episode goes on, up to one attempt per target plus one. After a failed
      attempt the robot returns home and the scene settles (``settle_time``) before the next
      observation; what it lifted falls back.

    ## Action Space
    As ``S2G-SingleObject-v0``: ``Box(5,)`` float32 ``[cx, cy, angle, width, height]``, one
    rectangle per attempt, checked the same way.

    ## Observation Space
    As ``S2G-SingleObject-v0`` (``rgb``, ``depth``, ``intrinsics``, ``instruction``, and with
    speech ``speech``, ``speech_length``); ``instruction`` names the whole sequence and
    ``speech`` speaks it, the same every step.

    ## Rewards
    1.0 for each step whose attempt succeeds (as in the single-object env: the object lifted
    and held alone; under ``"strict"`` it must be the current target, under ``"any"`` any named
    object not yet held), 0.0 otherwise.

    ## Starting State / Randomizations
    Those of the single-object env, plus the number of targets (``num_targets``) and their order.

    ## Episode End
    ``"strict"``: at the first failed step or when every target is held in order. ``"any"``:
    when every target is held or after ``len(targets) + 1`` attempts. ``step`` after that raises
    ``ResetNeededError``, as in the single-object env. A ``TimeLimit`` of 5 steps is registered,
    a guard that never truncates an episode at its last step.

    ## Info
    The single-object env's keys, for the current target: the first target in spoken order not
    yet held (``"strict"``: the one the next step attempts; after a step, ``target`` is the one it
    held, or on failure the one it was for). Also ``targets`` (categories in order),
    ``target_index``, ``order``, ``max_attempts``, ``per_target`` (each attempt's result),
    ``held`` (categories held, in the order they were lifted), ``episode_success`` (every target
    held under the env's ``order``) and ``episode_success_strict`` (every target held in the
    spoken order with no failed attempt: what ``"strict"`` would have scored, since the two
    rules see the same observations until their first difference).

    ## Arguments
    As ``S2G-SingleObject-v0``, plus ``order`` (``"strict"`` or ``"any"``) and ``num_targets`` (an
    integer or an inclusive ``[min, max]`` in [2, 3], default ``[2, 3]``); ``num_objects``
    defaults to ``[3, 6]`` and its minimum must be at least 3.

    ## Version History
    * v0: initial version; as ``S2G-SingleObject-v0``'s, and ``step`` after the episode ended
      now raises (it used to go on stepping and paying rewards). ``order`` (default
      ``"strict"``, the rule v0 always had) and ``num_targets`` (default ``[2, 3]``, v0's
      draw) were added without changing any seeded scene or the outcome of a strict episode;
      the ``TimeLimit`` went from 3 to 5 steps (an ``"any"`` episode takes up to 4), so a
      three-target episode no longer reports ``truncated=True`` beside ``terminated=True`` at
      its third step.
    """

    min_objects = 3

    def __init__(
        self,
        render_mode: str | None = None,
        order: str = "strict",
        num_targets: int | list[int] | tuple[int, int] = TARGET_COUNTS,
        **kwargs: Any,
    ) -> None:
        if not isinstance(order, str) or order not in ORDERS:
            raise ConfigError(f"order must be one of {ORDERS}, got {order!r}")
        self.order = order
        self.num_targets = _target_counts(num_targets)
        super().__init__(render_mode, **kwargs)
        self.held: list[str] = []  # body names, in the order they were lifted

    def _default_kwargs(self) -> dict:
        return {"num_objects": (3, 6)}

    def _num_targets(self, rng: np.random.Generator) -> int:
        return 3

    @property
    def max_attempts(self) -> int:
        """Attempts an episode may take: one per target (``"strict"``), one more (``"any"``)."""
        return len(self.targets) + (self.order == "any")

    def _sample_task(self, layout: Layout, rng: np.random.Generator) -> None:
        named = list(layout.objects)
        lo, hi = self.num_targets
        count = int(rng.integers(lo, min(hi, len(named)) + 1))
        visible = [o for o in named if self._gt_of(o.name).rects.shape[0]]
        pool = visible if len(visible) >= count else named
        order = rng.permutation(len(pool))[:count]
        chosen = [pool[i] for i in order]
        self.targets = tuple(o.name for o in chosen)
        self.target_parts = tuple(o.instance.grasps[0].part for o in chosen)
        self.instruction = sequence_instruction(
            [o.category for o in chosen], rng, self.config.phrasing
        )

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self.held = []
        return super().reset(seed=seed, options=options)

    def _target_index(self) -> int:
        if self.order == "strict":
            return min(self.step_index, len(self.targets) - 1)
        left = [i for i, t in enumerate(self.targets) if t not in self.held]
        return left[0] if left else len(self.targets) - 1

    def _attempt(self, action: np.ndarray, target: str) -> GraspOutcome:
        outcome = super()._attempt(action, target)
        if self.order == "any" and not outcome.success and len(outcome.held) == 1:
            held = outcome.held[0]
            if held in self.targets and held not in self.held:  # another named object
                outcome = replace(outcome, success=True, failure_reason="")
        return outcome

    def _advance(self, outcome: GraspOutcome) -> bool:
        if outcome.success:
            self.world.park(outcome.held[0], len(self.held))
            self.held.append(outcome.held[0])
        self.step_index += 1
        if len(self.held) == len(self.targets) or self.step_index >= self.max_attempts:
            return True
        if self.order == "strict":
            return not outcome.success
        if not outcome.success:  # what the hand lifted or pushed comes to rest before the next look
            self.world.go_home()
            self.world.step_for(self.config.settle_time)
        return False

    def _get_info(self) -> dict[str, Any]:
        info = super()._get_info()
        n = len(self.targets)
        info["targets"] = [self._category(t) for t in self.targets]
        info["target_index"] = self._target_index()
        info["order"] = self.order
        info["max_attempts"] = self.max_attempts
        info["per_target"] = list(self.results)
        info["held"] = [self._category(t) for t in self.held]
        info["episode_success"] = len(self.held) == n
        info["episode_success_strict"] = self.step_index == n and tuple(self.held) == self.targets
        return info


def _target_counts(value: Any) -> tuple[int, int]:
    """``num_targets`` as an inclusive (min, max) within :data:`TARGET_COUNTS`."""
    pair = (value, value) if _is_int(value) else value
    lo_ok, hi_ok = TARGET_COUNTS
    if not (
        isinstance(pair, list | tuple)
        and len(pair) == 2
        and all(_is_int(c) for c in pair)
        and lo_ok <= pair[0] <= pair[1] <= hi_ok
    ):
        raise ConfigError(
            f"num_targets must be an integer or [min, max] integers with {lo_ok} <= min <= max "
            f"<= {hi_ok}, got {value!r}"
        )
    return int(pair[0]), int(pair[1])
