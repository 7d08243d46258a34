"""``S2G-SingleObject-v0``: grasp the one object a command names, among distractors."""

from __future__ import annotations

import numpy as np

from s2g_bench.envs.base import TabletopGraspEnv
from s2g_bench.envs.instructions import single_instruction
from s2g_bench.sim.layout import Layout


class SingleObjectEnv(TabletopGraspEnv):
    """A humanoid at a table grasps the object named by a command, in one attempt.

    ## Task Description
    A Unitree-G1-style humanoid, legs fixed to a stand, faces a table holding 1-6 procedurally
    generated objects of distinct LVIS categories. The instruction names one target and a part
    ("grasp the mug by its handle"). The agent answers with one parallel-jaw grasp rectangle in
    head-camera pixels; the env plans the reach with mink, executes it in physics and scores it.

    ## Randomizations
    Per reset (seeded): the number of objects, their categories (from ``object_split``), every
    instance's shape, size, colour and mass, positions and yaws on the table, the target and
    its part, the instruction's phrasing; the voice, acoustic condition and speech seed; the
    camera noise's draw.

    ## Observation Space
    ``Dict``: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 metres, ``intrinsics`` (3, 3)
    float32 pixels, ``instruction`` text; with ``speech=True`` (the default) also ``speech``
    (N,) float32, the instruction spoken at 16 kHz and zero-padded to ``max_speech_seconds``,
    and ``speech_length`` int64, its valid samples. ``voices`` and ``acoustic_condition``
    choose who speaks and in which room; ``info`` names the ``voice`` and condition drawn.

    ## Action Space
    ``Box(5,)`` float32 ``[cx, cy, angle, width, height]``: centre in pixels, angle in radians
    counter-clockwise on screen from the image u axis to the jaws' opening direction, opening
    width and jaw height in pixels.

    ## Success Conditions
    After the lift and a hold, the target is at least ``lift_threshold`` (5 cm) above where it
    rested and touches the hand, and no other object is held. ``info["failure_reason"]`` is one
    of ``outside_image, no_surface, unreachable, ik_not_converged, missed, wrong_object,
    dropped`` (empty on success). The episode terminates after the attempt.
    """

    def _default_kwargs(self) -> dict:
        return {"num_objects": (1, 6)}

    def _num_targets(self, rng: np.random.Generator) -> int:
        return 1

    def _sample_task(self, layout: Layout, rng: np.random.Generator) -> None:
        named = list(layout.objects)
        target = named[int(rng.integers(len(named)))]
        gt = self._gt_of(target.name)
        parts = sorted(set(gt.parts)) or [target.instance.grasps[0].part]
        part = str(parts[int(rng.integers(len(parts)))])
        self.targets, self.target_parts = (target.name,), (part,)
        self.instruction = single_instruction(target.category, part, rng, self.config.phrasing)
