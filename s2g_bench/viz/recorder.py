"""A Gymnasium wrapper that writes each episode of a tabletop env to a Rerun ``.rrd`` file.

Entity paths by role: ``camera/rgb``, ``camera/depth``, ``camera/grasp/ground_truth``,
``camera/grasp/executed`` (2D, over the image), ``command``, ``outcome``, ``world/<body>`` (the
robot's and objects' meshes, posed over ``sim_time``), ``world/grasp/waypoints``, and
``metrics/target_lift``. Timelines: ``step`` (env steps) and ``sim_time`` (seconds).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import gymnasium as gym
import mujoco
import numpy as np

from s2g_bench.grasp import rectangle
from s2g_bench.viz.scene_meshes import body_meshes

if TYPE_CHECKING:
    from s2g_bench.envs.base import TabletopGraspEnv


def _require_rerun():
    try:
        import rerun as rr
    except ImportError as exc:  # pragma: no cover - rerun-sdk is a core dependency
        raise ImportError("recording needs rerun-sdk: pip install 'rerun-sdk==0.41.0'") from exc
    return rr


def rect_strips(rects: np.ndarray) -> list[np.ndarray]:
    """Closed polylines (5, 2), pixels, of (N, 5) or (5,) rectangles, for ``rr.LineStrips2D``."""
    rects = np.asarray(rects, np.float64).reshape(-1, 5)
    return [np.vstack([c, c[:1]]) for c in rectangle.corners(rects)] if len(rects) else []


class RerunRecorder(gym.Wrapper):
    """Records episodes of an S2G env to ``out_dir/episode_XXXX.rrd``.

    Args:
        env: An S2G env (``S2G-SingleObject-v0`` or ``S2G-MultiObject-v0``).
        out_dir: Folder for the recordings; created if missing.
        trajectory_every: Log the robot every this many control ticks (10 ms) of an attempt.
    """

    def __init__(self, env: gym.Env, out_dir: str | Path, trajectory_every: int = 3) -> None:
        super().__init__(env)
        self.rr = _require_rerun()
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.trajectory_every = trajectory_every
        self.episode = -1
        self.paths: list[Path] = []
        self._rec: Any = None  # rerun's RecordingStream of the episode in progress
        self._step = 0
        self._sim_time = 0.0
        self._scratch: Any = None  # mujoco.MjData for kinematics of logged states

    @property
    def base(self) -> TabletopGraspEnv:
        """The wrapped S2G env itself (its world, executor and targets)."""
        return cast("TabletopGraspEnv", self.env.unwrapped)

    # --- episode life cycle -----------------------------------------------------------------
    def reset(self, **kwargs: Any):
        self._finish()
        obs, info = self.env.reset(**kwargs)
        base = self.base
        base.executor.record_every = self.trajectory_every
        self.episode += 1
        path = self.out_dir / f"episode_{self.episode:04d}.rrd"
        self._rec = self.rr.RecordingStream("s2g_bench", recording_id=f"episode-{self.episode}")
        self._rec.save(path)
        self.paths.append(path)
        self._step, self._sim_time = 0, 0.0
        self._scratch = mujoco.MjData(base.world.model)
        self._log_static(base)
        self._log_frame(obs, info, base.world.loaded()[1].qpos)
        return obs, info

    def step(self, action):
        base = self.base
        obs_before_t = self._sim_time
        obs, reward, terminated, truncated, info = self.env.step(action)
        rr, rec = self.rr, self._rec
        outcome = info.get("outcome")
        if outcome is not None:
            for t, qpos in outcome.trajectory:
                rec.set_time("sim_time", duration=obs_before_t + t)
                self._log_bodies(base, qpos)
            if outcome.waypoints is not None:
                rec.log(
                    "world/grasp/waypoints",
                    rr.Points3D(outcome.waypoints, radii=0.008, colors=[255, 200, 0]),
                )
            self._sim_time = obs_before_t + outcome.sim_time
        rec.set_time("sim_time", duration=self._sim_time)
        rec.log(
            "camera/grasp/executed",
            rr.LineStrips2D(
                rect_strips(np.asarray(action)),
                colors=[255, 60, 60],
                radii=1.0,
                labels=[info["target"]],
            ),
        )
        text = (
            f"target: {info['target']}\nsuccess: {info['success']}\n"
            f"failure: {info['failure_reason'] or '-'}\ngrasped: {info['grasped_object']}"
        )
        rec.log("outcome", rr.TextDocument(text))
        self._step += 1
        self._log_frame(obs, info, base.world.loaded()[1].qpos)
        if terminated or truncated:
            self._finish()
        return obs, reward, terminated, truncated, info

    def close(self) -> None:
        self._finish()
        super().close()

    def _finish(self) -> None:
        if self._rec is not None:
            self._rec.flush()
            self._rec.disconnect()
            self._rec = None

    # --- logging ----------------------------------------------------------------------------
    def _log_static(self, base) -> None:
        rr, rec = self.rr, self._rec
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        for mesh in body_meshes(base.world.model):
            rec.log(
                f"world/{mesh.name}",
                rr.Mesh3D(
                    vertex_positions=mesh.vertices,
                    triangle_indices=mesh.faces,
                    vertex_colors=mesh.colors,
                ),
                static=True,
            )

    def _log_bodies(self, base, qpos: np.ndarray) -> None:
        model, scratch = base.world.model, self._scratch
        scratch.qpos[:] = qpos
        mujoco.mj_kinematics(model, scratch)
        for body in range(1, model.nbody):
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body) or f"body{body}"
            self._rec.log(
                f"world/{name}",
                self.rr.Transform3D(
                    translation=scratch.xpos[body], mat3x3=scratch.xmat[body].reshape(3, 3)
                ),
            )

    def _log_frame(self, obs: dict, info: dict, qpos: np.ndarray) -> None:
        rr, rec = self.rr, self._rec
        base = self.base
        rec.set_time("step", sequence=self._step)
        rec.set_time("sim_time", duration=self._sim_time)
        rec.log("camera/rgb", rr.Image(obs["rgb"]))
        rec.log("camera/depth", rr.DepthImage(obs["depth"], meter=1.0))
        rec.log(
            "camera/grasp/ground_truth",
            rr.LineStrips2D(
                rect_strips(info["target_grasps"][: info["target_grasps_count"]]),
                colors=[60, 220, 60],
                radii=0.6,
            ),
        )
        rec.log("command", rr.TextDocument(str(obs["instruction"])))
        if base.targets:
            rec.log(
                "metrics/target_lift",
                rr.Scalars(
                    [
                        base.world.lift_height(
                            base.targets[min(base.step_index, len(base.targets) - 1)]
                        )
                    ]
                ),
            )
        self._log_bodies(base, qpos)
