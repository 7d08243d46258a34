"""``S2G-SingleObject-v0``: grasp the one object a command names, among distractors."""

from __future__ import annotations

import numpy as np

from s2g_bench.envs.base import TabletopGraspEnv
from s2g_bench.envs.instructions import single_instruction
from s2g_bench.sim.layout import Layout


class SingleObjectEnv(TabletopGraspEnv):
    """A humanoid at a table grasps the object named by a command, in one attempt.

    ## Description
    A Unitree-G1-style humanoid, legs fixed to a stand, faces a table holding 1-6 procedurally
    generated objects of distinct LVIS categories. The instruction names one target and a part
    ("grasp the mug by its handle"). The agent answers with one parallel-jaw grasp rectangle in
    head-camera pixels; the env plans the reach with mink, executes it in physics and scores it.

    ## Action Space
    ``Box(5,)`` float32 ``[cx, cy, angle, width, height]`` for a W x H image: the centre in
    pixels (OpenCV convention), ``cx`` in [-W, 2W - 1] and ``cy`` in [-H, 2H - 1]; the angle in
    [-pi, pi] radians, counter-clockwise on screen from the image u axis to the jaws' opening
    direction; the opening width and jaw height in pixels, in [0.001, 2 max(W, H)]. A centre
    outside the image (but inside the Box) is a scored failure, ``outside_image``. ``step``
    raises :class:`~s2g_bench.errors.InvalidActionError` for any other shape, for a dtype that
    is not integer or floating (bool, complex, object, string), for NaN or inf and for a value
    outside the Box.

    ## Observation Space
    ``Dict``: ``rgb`` ``Box(0, 255, (H, W, 3), uint8)`` with the camera noise applied,
    ``depth`` ``Box(0, 100, (H, W), float32)`` metres, ``intrinsics`` ``Box(0, 1e5, (3, 3),
    float32)`` pixels, ``instruction`` ``Text(256)``; with ``speech=True`` (the default) also
    ``speech`` ``Box(-1, 1, (N,), float32)``, the instruction spoken at 16 kHz and zero-padded
    to N = 16000 ``max_speech_seconds``, and ``speech_length`` ``Box(0, N, (), int64)``, its
    valid samples.

    ## Rewards
    1.0 when the attempt succeeds, 0.0 otherwise. Success: after the lift and a hold
    (``hold_time``), the target is at least ``lift_threshold`` (5 cm) above where it rested and
    touches the hand, and no other object is held.

    ## Starting State / Randomizations
    Per reset (seeded): the number of objects, their categories (from ``object_split``), every
    instance's shape, size, colour and mass, positions and yaws on the table, the target and
    its part, the instruction's phrasing; the voice, acoustic condition and speech seed; the
    camera noise's draw. The robot starts at its home posture, the objects settled.

    ## Episode End
    The episode terminates after the one attempt. ``step`` after that, or before ``reset``,
    raises ``ResetNeededError``; ``reset``, ``step`` or ``render`` after ``close`` raises
    ``EnvClosedError`` (both in :mod:`s2g_bench.envs.lifecycle`).

    ## Info
    On ``reset`` and ``step``: ``target`` (category), ``target_part``, ``target_grasps``
    ((16, 5) float32 ground-truth rectangles of the target, the first ``target_grasps_count``
    rows valid and zeros after: a fixed shape, so vector envs stack it), ``target_grasps_count``
    (int), ``target_grasp_parts`` (a part name per valid row), ``objects`` (categories on the
    table), ``voice``, ``acoustic_condition``, ``speech_seed``, ``object_grasps`` (by
    category: (K, 5) rectangles and part names). After ``step`` also ``success``,
    ``failure_reason`` (empty on success, else one of ``outside_image, no_surface,
    unreachable, ik_not_converged, missed, wrong_object, dropped``), ``grasped_object``,
    ``arm``, ``sim_time`` and ``outcome`` (the :class:`~s2g_bench.sim.grasp_exec.GraspOutcome`).

    ## Arguments
    JSON-serializable kwargs (:func:`~s2g_bench.envs.config.make_config`): ``resolution``,
    ``camera_noise``, ``object_split``, ``num_objects`` (default ``[1, 6]``), ``settle_time``,
    ``hold_time``, ``lift_threshold``, ``speech``, ``voices``, ``acoustic_condition``,
    ``phrasing``, ``max_speech_seconds``, and ``render_mode="rgb_array"`` (``render()`` gives
    the third-person view, (360, 480, 3) uint8). A bad value raises
    :class:`~s2g_bench.errors.ConfigError` naming it and what is allowed.

    ## Version History
    * v0: initial version. Actions outside the Box (and the Box itself: centre within one image
      size of the image, angle in [-pi, pi], sides in (0, 2 max(W, H)]), settings out of range
      and calls out of order raise instead of running; ``info["target_grasps"]`` is padded to
      16 rows with ``target_grasps_count``. Seeded scenes and outcomes of valid actions are
      unchanged.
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
