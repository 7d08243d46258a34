"""Inverse kinematics for the humanoid's hands with mink (differential IK, daqp QP solver).

:class:`HandIK` moves one arm (and the waist) so that the arm's grasp site reaches a target pose;
the other arm and the fingers are frozen by an equality constraint (mink's ``DofFreezingTask``).
Each solve iterates full Gauss-Newton steps of a QP with a frame task on the grasp site, a small
posture task toward a "ready" posture and the joint limits; when it does not converge (usually
because a joint sits at its limit) it restarts from other seed postures.

Solutions are given for the joints ``WAIST_JOINTS + ARM_JOINTS[arm]`` in that order.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from s2g_bench.errors import ConfigError
from s2g_bench.sim.humanoid import (
    ARM_JOINTS,
    ARMS,
    GRASP_SITE,
    HOME_POSTURE,
    READY_POSTURE,
    WAIST_JOINTS,
    load_humanoid_model,
)

_MAX_STEP = 0.5  # rad, largest joint change in one iteration


@dataclass(frozen=True)
class IKResult:
    """One IK solution.

    Attributes:
        arm: "left" or "right".
        joint_names: the solved joints, ``WAIST_JOINTS + ARM_JOINTS[arm]``.
        q: (10,) joint positions in rad, in ``joint_names`` order.
        converged: whether both tolerances were met.
        pos_error: distance of the grasp site from the target, metres.
        rot_error: angle between the site's and the target's orientation, rad.
        iterations: QP iterations spent, over all restarts.
    """

    arm: str
    joint_names: tuple[str, ...]
    q: np.ndarray
    converged: bool
    pos_error: float
    rot_error: float
    iterations: int

    def as_dict(self) -> dict[str, float]:
        """Joint name -> position, rad."""
        return {name: float(v) for name, v in zip(self.joint_names, self.q, strict=True)}


def top_down_rotation(yaw: float) -> np.ndarray:
    """(3, 3) grasp-site orientation pointing straight down with the closing axis at ``yaw``.

    The site's +z (approach) is world -z and its +y (closing axis) is (cos yaw, sin yaw, 0).
    """
    y = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    z = np.array([0.0, 0.0, -1.0])
    return np.column_stack([np.cross(y, z), y, z])


def _rotation_angle(r_a: np.ndarray, r_b: np.ndarray) -> float:
    cos = (np.trace(r_a.T @ r_b) - 1.0) / 2.0
    return float(np.arccos(np.clip(cos, -1.0, 1.0)))


class HandIK:
    """Top-down and general hand IK for the humanoid.

    Args:
        model: the model to solve on; by default the robot alone (``g1_s2g.xml``). A scene model
            with objects works too (joints are mapped by name) but each iteration is slower.
        use_waist: let the waist joints move (they extend the reach by leaning the torso).
        position_cost: frame-task weight on position (per metre).
        orientation_cost: frame-task weight on orientation (per rad).
        posture_cost: posture-task weight on the arm joints (per rad).
        waist_posture_cost: posture-task weights on (yaw, roll, pitch) of the waist, higher than
            the arm's so that the torso leans only as far as the reach needs (the G1's arms are
            short: top-down grasps near the table need the waist); roll, which tilts the head
            camera sideways, is the most expensive.
        damping: Levenberg-Marquardt damping of the QP.
    """

    def __init__(
        self,
        model: mujoco.MjModel | None = None,
        *,
        use_waist: bool = True,
        position_cost: float = 1.0,
        orientation_cost: float = 0.5,
        posture_cost: float = 1e-2,
        waist_posture_cost: tuple[float, float, float] = (5e-2, 1e-1, 5e-2),
        damping: float = 1e-3,
    ) -> None:
        self.model = load_humanoid_model() if model is None else model
        self.use_waist = use_waist
        self.damping = damping
        self._config = mink.Configuration(self.model)
        self._limit = mink.ConfigurationLimit(self.model)
        self._q_home = self._config.q.copy()
        for name, value in HOME_POSTURE.items():
            self._q_home[self._qadr(name)] = value

        self._frame: dict[str, mink.FrameTask] = {}
        self._posture: dict[str, mink.PostureTask] = {}
        self._freeze: dict[str, mink.DofFreezingTask] = {}
        self._seeds: dict[str, list[np.ndarray]] = {}
        for arm in ARMS:
            self._frame[arm] = mink.FrameTask(
                GRASP_SITE[arm], "site", position_cost=position_cost,
                orientation_cost=orientation_cost, lm_damping=1e-2,
            )  # fmt: skip
            cost = np.zeros(self.model.nv)
            for name in ARM_JOINTS[arm]:
                cost[self._dadr(name)] = posture_cost
            for name, waist_cost in zip(WAIST_JOINTS, waist_posture_cost, strict=True):
                cost[self._dadr(name)] = waist_cost
            posture = mink.PostureTask(self.model, cost=cost)
            self._posture[arm] = posture
            moving = {self._dadr(n) for n in self.joint_names(arm)}
            if not use_waist:
                moving -= {self._dadr(n) for n in WAIST_JOINTS}
            frozen = [i for i in range(self.model.nv) if i not in moving]
            self._freeze[arm] = mink.DofFreezingTask(self.model, frozen)
            ready = self._q_home.copy()
            for name, value in READY_POSTURE[arm].items():
                ready[self._qadr(name)] = value
            # Seeds: ready; the elbow out to the side; the forearm raised.
            seeds = [ready]
            for deltas in ({"shoulder_roll": 0.5, "shoulder_yaw": 0.8}, {"elbow": -0.4}):
                seed = ready.copy()
                for stem, delta in deltas.items():
                    sign = -1.0 if arm == "right" and stem != "elbow" else 1.0
                    seed[self._qadr(f"{arm}_{stem}_joint")] += sign * delta
                seeds.append(seed)
            self._seeds[arm] = seeds

    def joint_names(self, arm: str) -> tuple[str, ...]:
        """The joints a solution for ``arm`` holds: ``WAIST_JOINTS + ARM_JOINTS[arm]``."""
        self._check_arm(arm)
        return WAIST_JOINTS + ARM_JOINTS[arm]

    @staticmethod
    def arm_vector(result: IKResult) -> np.ndarray:
        """(10,) joint targets of a solution, ordered like ``humanoid.arm_actuator_ids``."""
        return result.q.copy()

    def forward(
        self, arm: str, q: np.ndarray | Mapping[str, float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Grasp-site pose for the arm's joint values: ((3,) position m, (3, 3) rotation)."""
        self._config.update(self._full_q(arm, q))
        pose = self._config.get_transform_frame_to_world(GRASP_SITE[arm], "site")
        return pose.translation(), pose.rotation().as_matrix()

    def solve(
        self,
        arm: str,
        target_pos: np.ndarray,
        target_rot: np.ndarray,
        q_init: np.ndarray | Mapping[str, float] | None = None,
        max_iters: int = 40,
        pos_tol: float = 0.005,
        rot_tol: float = 0.05,
    ) -> IKResult:
        """Solves for the grasp site of ``arm`` at ``target_pos`` (3,) m with ``target_rot`` (3, 3).

        Args:
            arm: "left" or "right".
            target_pos: world position of the grasp site, metres.
            target_rot: world orientation of the grasp site (columns are its x, y, z axes).
            q_init: start posture: an array in ``joint_names(arm)`` order or a dict by joint name
                (missing joints take the ready posture). Tried first, then the built-in seeds.
            max_iters: iterations per seed.
            pos_tol: position tolerance, metres.
            rot_tol: orientation tolerance, rad.

        Returns:
            The first converged solution, or the one closest to the target if none converged.
        """
        self._check_arm(arm)
        target_pos = np.asarray(target_pos, dtype=float).reshape(3)
        target_rot = np.asarray(target_rot, dtype=float).reshape(3, 3)
        target = mink.SE3.from_rotation_and_translation(
            mink.SO3.from_matrix(target_rot), target_pos
        )
        frame, posture = self._frame[arm], self._posture[arm]
        frame.set_target(target)
        seeds = list(self._seeds[arm])
        if q_init is not None:
            seeds.insert(0, self._full_q(arm, q_init))
        best: tuple[float, np.ndarray, float, float] | None = None
        total_iters = 0
        for seed in seeds:
            posture.set_target(seed)
            q, pos_err, rot_err, iters = self._iterate(arm, seed, target_pos, target_rot, max_iters)
            total_iters += iters
            converged = pos_err <= pos_tol and rot_err <= rot_tol
            score = pos_err / pos_tol + rot_err / rot_tol
            if best is None or score < best[0]:
                best = (score, q, pos_err, rot_err)
            if converged:
                break
        assert best is not None
        _, q, pos_err, rot_err = best
        names = self.joint_names(arm)
        return IKResult(
            arm=arm,
            joint_names=names,
            q=np.array([q[self._qadr(n)] for n in names]),
            converged=bool(pos_err <= pos_tol and rot_err <= rot_tol),
            pos_error=pos_err,
            rot_error=rot_err,
            iterations=total_iters,
        )

    def solve_top_down(
        self,
        arm: str,
        target_pos: np.ndarray,
        yaw: float,
        q_init: np.ndarray | Mapping[str, float] | None = None,
        **kwargs,
    ) -> IKResult:
        """Top-down grasp at ``target_pos`` with the closing axis at ``yaw`` rad (world frame).

        A parallel-jaw grasp is the same at ``yaw`` and ``yaw + pi``: both are tried and the
        first converged one (or the closer) is returned. Keyword arguments go to :meth:`solve`.
        """
        first = self.solve(arm, target_pos, top_down_rotation(yaw), q_init, **kwargs)
        if first.converged:
            return first
        second = self.solve(arm, target_pos, top_down_rotation(yaw + np.pi), q_init, **kwargs)
        if second.converged or second.pos_error < first.pos_error:
            return second
        return first

    def solve_path(
        self,
        arm: str,
        waypoints: Sequence[tuple[np.ndarray, np.ndarray]],
        q_init: np.ndarray | Mapping[str, float] | None = None,
        **kwargs,
    ) -> list[IKResult]:
        """Solves a chain of (position, rotation) waypoints, each seeded with the previous answer.

        Used for pre-grasp -> grasp -> lift so that consecutive postures stay close. Keyword
        arguments go to :meth:`solve`.
        """
        results: list[IKResult] = []
        q = q_init
        for pos, rot in waypoints:
            result = self.solve(arm, pos, rot, q, **kwargs)
            results.append(result)
            q = result.q
        return results

    # Internals.

    def _iterate(
        self, arm: str, seed: np.ndarray, pos: np.ndarray, rot: np.ndarray, max_iters: int
    ) -> tuple[np.ndarray, float, float, int]:
        config = self._config
        config.update(seed.copy())
        tasks = [self._frame[arm], self._posture[arm]]
        site = GRASP_SITE[arm]
        pos_err = rot_err = np.inf
        it = 0
        for it in range(max_iters + 1):
            pose = config.get_transform_frame_to_world(site, "site")
            pos_err = float(np.linalg.norm(pose.translation() - pos))
            rot_err = _rotation_angle(pose.rotation().as_matrix(), rot)
            if (pos_err < 1e-3 and rot_err < 1e-2) or it == max_iters:
                break
            if pos_err < 0.01 and rot_err < 0.1:
                # Near the target the posture prior would bias the answer: re-centre it on the
                # current posture, where it only damps the step.
                self._posture[arm].set_target(config.q)
            v = mink.solve_ik(
                config, tasks, dt=1.0, solver="daqp", damping=self.damping,
                limits=[self._limit], constraints=[self._freeze[arm]],
            )  # fmt: skip
            step = float(np.max(np.abs(v)))
            if step > _MAX_STEP:
                v *= _MAX_STEP / step
            config.integrate_inplace(v, 1.0)
        return config.q.copy(), pos_err, rot_err, it

    def _full_q(self, arm: str, q: np.ndarray | Mapping[str, float]) -> np.ndarray:
        full = self._seeds[arm][0].copy()
        names = self.joint_names(arm)
        if isinstance(q, Mapping):
            for name, value in q.items():
                full[self._qadr(name)] = value
            return full
        q = np.asarray(q, dtype=float)
        if q.shape != (len(names),):
            raise ConfigError(
                f"q must have shape ({len(names)},) ordered as {names}, got {q.shape}"
            )
        for name, value in zip(names, q, strict=True):
            full[self._qadr(name)] = value
        return full

    def _qadr(self, joint: str) -> int:
        try:
            return int(self.model.joint(joint).qposadr[0])
        except KeyError as exc:
            raise ConfigError(f"joint {joint!r} is not in the IK model") from exc

    def _dadr(self, joint: str) -> int:
        return int(self.model.joint(joint).dofadr[0])

    @staticmethod
    def _check_arm(arm: str) -> None:
        if arm not in ARMS:
            raise ConfigError(f"arm must be one of {ARMS}, got {arm!r}")
