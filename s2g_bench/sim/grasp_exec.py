"""Executes one top-down grasp in physics: plan with mink, track with the position actuators.

The plan has four waypoints for the chosen arm: pre-grasp (above the grasp), grasp, and lift,
solved by :class:`~s2g_bench.sim.ik.HandIK` from the home posture; the physics tracks smooth
joint-space interpolations between them while the hand opens, closes and lifts. The attempt is
scored after a hold: which objects are held above the table by that hand.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from s2g_bench.sim import humanoid
from s2g_bench.sim.grasp_pose import GraspPose
from s2g_bench.sim.ik import HandIK
from s2g_bench.sim.world import TabletopWorld

PREGRASP_HEIGHT = 0.10  # metres above the grasp
LIFT_HEIGHT = 0.14  # metres above the grasp
PATH_STEP = 0.02  # metres between IK waypoints of the descent and the lift: straight motions
FAILURE_REASONS = (
    "outside_image", "no_surface", "unreachable", "ik_not_converged", "missed", "wrong_object",
    "dropped",
)  # fmt: skip


def path_points(grasp: GraspPose) -> tuple[np.ndarray, int]:
    """Hand positions of the plan: pre-grasp down to the grasp, then up to the lift.

    Returns:
        (M, 3) world positions, metres, 2 cm apart; the index of the grasp among them.
    """
    n_down = int(np.ceil(PREGRASP_HEIGHT / PATH_STEP))
    n_up = int(np.ceil(LIFT_HEIGHT / PATH_STEP))
    heights = [PREGRASP_HEIGHT * (1 - i / n_down) for i in range(n_down + 1)]
    heights += [LIFT_HEIGHT * i / n_up for i in range(1, n_up + 1)]
    return grasp.position + np.outer(heights, [0.0, 0.0, 1.0]), n_down


@dataclass(frozen=True)
class Phase:
    """A segment of the motion: pass through joint waypoints over ``duration`` seconds."""

    name: str
    duration: float
    arm_q: list[np.ndarray]  # (n,) joint targets passed in order; empty keeps the posture
    opening: float  # gripper command, metres


@dataclass
class GraspOutcome:
    """What one attempt did.

    Attributes:
        success: The target is held above the table and nothing else is.
        failure_reason: One of :data:`FAILURE_REASONS`, empty on success.
        held: Names of the objects held after the hold.
        arm: ``"left"`` or ``"right"``, empty if no arm moved.
        sim_time: Simulated seconds the attempt took.
        waypoints: (3, 3) world positions of pre-grasp, grasp and lift, metres, if planned.
        trajectory: Sampled (time, qpos) pairs for recording, if requested.
    """

    success: bool
    failure_reason: str
    held: tuple[str, ...] = ()
    arm: str = ""
    sim_time: float = 0.0
    waypoints: np.ndarray | None = None
    trajectory: list[tuple[float, np.ndarray]] = field(default_factory=list)


class GraspExecutor:
    """Plans and runs grasps in a :class:`TabletopWorld`.

    Args:
        world: The world whose robot executes the grasps.
        hold_time: Seconds the lifted object is held before scoring.
        lift_threshold: Metres above rest that count as held.
    """

    def __init__(self, world: TabletopWorld, hold_time: float = 0.5, lift_threshold: float = 0.05):
        self.world = world
        self.ik = HandIK()
        self.hold_time = hold_time
        self.lift_threshold = lift_threshold
        self.record_every = 0  # physics steps between recorded qpos samples; 0 records none

    def _arms_for(self, point: np.ndarray) -> list[str]:
        """Arms to try for a point, nearest shoulder first; empty when beyond both."""
        dists = {}
        for arm in ("left", "right"):
            shoulder = humanoid.shoulder_position(self.world.model, self.world.data, arm)
            dists[arm] = float(np.linalg.norm(point - shoulder))
        return [a for a in sorted(dists, key=dists.__getitem__) if dists[a] <= humanoid.ARM_REACH]

    def plan(self, grasp: GraspPose) -> tuple[str, list[np.ndarray], int] | str:
        """Solves IK along pre-grasp -> grasp -> lift, straight lines in 2 cm steps.

        Returns:
            ``(arm, joint targets, index of the grasp waypoint)`` or a failure reason. Both
            jaw orientations (yaw and yaw + pi) are tried; the one with less joint travel wins.
        """
        arms = self._arms_for(grasp.position)
        if not arms:
            return "unreachable"
        points, n_down = path_points(grasp)
        best = None
        for arm in arms:
            for flip in (False, True):
                rot = grasp.rotation(flip)
                results = self.ik.solve_path(arm, [(p, rot) for p in points])
                if all(r.converged for r in results):
                    qs = [self.ik.arm_vector(r) for r in results]
                    travel = float(np.abs(np.diff(np.array(qs), axis=0)).sum())
                    if best is None or travel < best[0]:
                        best = (travel, arm, qs)
            if best is not None:
                break
        if best is None:
            return "ik_not_converged"
        return best[1], best[2], n_down

    def execute(self, grasp: GraspPose, target: str) -> GraspOutcome:
        """Plans and runs one grasp of the object named ``target`` (a body name)."""
        planned = self.plan(grasp)
        if isinstance(planned, str):
            return GraspOutcome(False, planned)
        arm, qs, k = planned
        open_w = grasp.opening
        phases = [
            Phase("pregrasp", 0.6, qs[:1], open_w),
            Phase("approach", 0.4, qs[1 : k + 1], open_w),
            Phase("close", 0.35, [], 0.0),
            Phase("lift", 0.5, qs[k + 1 :], 0.0),
            Phase("hold", self.hold_time, [], 0.0),
        ]
        outcome = GraspOutcome(False, "", arm=arm)
        points, _ = path_points(grasp)
        outcome.waypoints = points[[0, k, -1]]  # pre-grasp, grasp, lift
        peak_target = self._track(arm, phases, target, outcome)
        held = tuple(
            name
            for name in self.world.object_bodies
            if self.world.lift_height(name) >= self.lift_threshold
            and self.world.touching_hand(name, arm)
        )
        outcome.held = held
        if held == (target,):
            outcome.success = True
        elif held:
            outcome.failure_reason = "wrong_object"
        elif peak_target >= self.lift_threshold:
            outcome.failure_reason = "dropped"
        else:
            outcome.failure_reason = "missed"
        return outcome

    def _track(self, arm: str, phases: list[Phase], target: str, outcome: GraspOutcome) -> float:
        """Runs the phases in physics; returns the target's highest lift during the lift."""
        world = self.world
        model, data = world.model, world.data
        assert model is not None and data is not None  # a grasp runs in a loaded world
        act = humanoid.arm_actuator_ids(model, arm)
        grip = humanoid.gripper_actuator_id(model, arm)
        q_now = data.ctrl[act].copy()
        opening_now = float(data.ctrl[grip])
        dt = model.opt.timestep
        substeps = 5  # controls are updated every 10 ms; mj_step runs the steps in between
        peak = -np.inf
        t = 0.0
        for phase in phases:
            path = np.array([q_now, *phase.arm_q])  # (m + 1, n) joint waypoints
            n = max(1, round(phase.duration / (dt * substeps)))
            for i in range(1, n + 1):
                s = i / n
                s = s * s * (3 - 2 * s)  # smoothstep: zero velocity at both ends
                x = s * (len(path) - 1)  # position along the piecewise-linear joint path
                j = min(int(x), len(path) - 2) if len(path) > 1 else 0
                q_cmd = path[j] + (x - j) * (path[j + 1] - path[j]) if len(path) > 1 else path[0]
                data.ctrl[act] = q_cmd
                data.ctrl[grip] = opening_now + min(1.0, 2 * s) * (phase.opening - opening_now)
                mujoco.mj_step(model, data, nstep=substeps)
                t += dt * substeps
                if phase.name in ("lift", "hold"):
                    peak = max(peak, world.lift_height(target))
                if self.record_every and i % self.record_every == 0:
                    outcome.trajectory.append((t, data.qpos.copy()))
            q_now, opening_now = path[-1], phase.opening
        outcome.sim_time = t
        return peak
