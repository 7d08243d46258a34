"""The simulated tabletop: humanoid, table and a layout of objects, compiled and rendered.

A :class:`TabletopWorld` owns one MuJoCo model at a time. ``load(layout)`` compiles the scene
with that layout's objects (their meshes differ per instance), puts the robot at home and lets
the objects settle; the rest are queries and small edits the envs and the grasp executor need.
"""

from __future__ import annotations

import mujoco
import numpy as np

from s2g_bench.sim import humanoid
from s2g_bench.sim.camera import PinholeCamera
from s2g_bench.sim.layout import Layout
from s2g_bench.sim.objects import add_to_spec
from s2g_bench.sim.render import OffscreenRenderer

_PARK_Z = 0.05  # parked objects rest on the floor, out of the camera's view


class TabletopWorld:
    """The physics and rendering of one tabletop scene.

    Args:
        width: Head-camera image width, pixels.
        height: Head-camera image height, pixels.
        settle_time: Seconds of physics after a reset, so objects come to rest.
    """

    def __init__(self, width: int = 224, height: int = 224, settle_time: float = 0.3) -> None:
        self.width, self.height = width, height
        self.settle_time = settle_time
        # Made on first use, not here: a process forked before then starts with no GL context.
        self.renderer: OffscreenRenderer | None = None
        self._overview: OffscreenRenderer | None = None
        self.spec: mujoco.MjSpec | None = None
        self.model: mujoco.MjModel | None = None
        self.data: mujoco.MjData | None = None
        self.layout: Layout | None = None
        self.object_bodies: dict[str, int] = {}
        self.rest_z: dict[str, float] = {}
        self._geom_object = np.zeros(0, np.int32)

    # --- building -------------------------------------------------------------------------
    def load(self, layout: Layout) -> None:
        """Compiles the scene with ``layout``'s objects and lets them settle."""
        spec = humanoid.load_scene_spec()
        spec.visual.global_.offwidth = max(spec.visual.global_.offwidth, self.width)
        spec.visual.global_.offheight = max(spec.visual.global_.offheight, self.height)
        for obj in layout.objects:
            add_to_spec(spec, obj.instance, obj.name, obj.position, obj.yaw)
        self.spec, self.model = spec, spec.compile()
        self.data = mujoco.MjData(self.model)
        self.layout = layout
        self.object_bodies = {
            obj.name: mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, obj.name)
            for obj in layout.objects
        }
        # Maps geom id -> index of the object in the layout, -1 for robot, table, floor.
        self._geom_object = np.full(self.model.ngeom, -1, np.int32)
        for index, obj in enumerate(layout.objects):
            self._geom_object[self.model.geom_bodyid == self.object_bodies[obj.name]] = index
        humanoid.set_home(self.model, self.data)
        mujoco.mj_forward(self.model, self.data)
        self._head().set_model(self.model, self.spec)
        if self._overview is not None:
            self._overview.set_model(self.model, self.spec)
        self.step_for(self.settle_time)
        self.rest_z = {name: float(self.data.xpos[b, 2]) for name, b in self.object_bodies.items()}

    def loaded(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        """The compiled model and its data; :meth:`load` must have been called."""
        assert self.model is not None and self.data is not None, "TabletopWorld.load first"
        return self.model, self.data

    # --- physics --------------------------------------------------------------------------
    @property
    def timestep(self) -> float:
        model, _ = self.loaded()
        return float(model.opt.timestep)

    def step_for(self, seconds: float) -> None:
        """Advances physics by ``seconds`` with the current controls."""
        mujoco.mj_step(self.model, self.data, nstep=max(1, round(seconds / self.timestep)))

    def go_home(self) -> None:
        """Puts the robot back at its home posture (kinematically), objects untouched."""
        humanoid.set_home(self.model, self.data)
        mujoco.mj_forward(self.model, self.data)

    def park(self, name: str, slot: int) -> None:
        """Moves an object off the table onto the floor behind the robot, at rest."""
        model, data = self.loaded()
        body = self.object_bodies[name]
        joint = model.body_jntadr[body]
        qadr, vadr = model.jnt_qposadr[joint], model.jnt_dofadr[joint]
        data.qpos[qadr : qadr + 7] = [-1.0, -1.0 + 0.4 * slot, _PARK_Z, 1, 0, 0, 0]
        data.qvel[vadr : vadr + 6] = 0.0
        mujoco.mj_forward(model, data)

    # --- queries --------------------------------------------------------------------------
    def object_position(self, name: str) -> np.ndarray:
        """(3,) world position of an object's frame, metres."""
        _, data = self.loaded()
        return data.xpos[self.object_bodies[name]].copy()

    def object_rotation(self, name: str) -> np.ndarray:
        """(3, 3) world rotation of an object's frame."""
        _, data = self.loaded()
        return data.xmat[self.object_bodies[name]].reshape(3, 3).copy()

    def lift_height(self, name: str) -> float:
        """How far an object is above where it came to rest after the reset, metres."""
        _, data = self.loaded()
        return float(data.xpos[self.object_bodies[name], 2]) - self.rest_z[name]

    def touching_hand(self, name: str, arm: str) -> bool:
        """Whether an object touches the given hand's fingers or palm."""
        model, data = self.loaded()
        body = self.object_bodies[name]
        hand_bodies = humanoid.hand_body_ids(model, arm)
        for i in range(data.ncon):
            con = data.contact[i]
            b1 = model.geom_bodyid[con.geom1]
            b2 = model.geom_bodyid[con.geom2]
            if (b1 == body and b2 in hand_bodies) or (b2 == body and b1 in hand_bodies):
                return True
        return False

    def camera(self) -> PinholeCamera:
        """The head RGB-D camera at its current pose."""
        return PinholeCamera.from_mujoco(
            self.model, self.data, humanoid.HEAD_CAMERA, self.width, self.height
        )

    # --- rendering ------------------------------------------------------------------------
    def observe(self) -> tuple[np.ndarray, np.ndarray]:
        """Head-camera RGB (H, W, 3) uint8 and depth (H, W) float32 metres."""
        return self._head().rgb_depth(self.data, humanoid.HEAD_CAMERA)

    def object_mask(self) -> np.ndarray:
        """(H, W) int32: index of the layout object seen at each pixel, -1 for anything else."""
        geoms = self._head().segmentation(self.data, humanoid.HEAD_CAMERA)
        lut = np.concatenate([self._geom_object, [-1]])
        return lut[np.where(geoms < 0, len(lut) - 1, geoms)]

    def _head(self) -> OffscreenRenderer:
        """The head camera's renderer, made on first use."""
        if self.renderer is None:
            self.renderer = OffscreenRenderer(self.width, self.height)
        return self.renderer

    def render_overview(self, width: int = 480, height: int = 360) -> np.ndarray:
        """Third-person RGB view (H, W, 3) uint8 for ``render_mode="rgb_array"``."""
        if self._overview is None or (self._overview.width, self._overview.height) != (
            width,
            height,
        ):
            self._overview = OffscreenRenderer(width, height)
            self._overview.set_model(self.model, self.spec)
        rgb, _ = self._overview.rgb_depth(self.data, humanoid.OVERVIEW_CAMERA)
        return rgb

    def close(self) -> None:
        if self.renderer is not None:
            self.renderer.close()
        if self._overview is not None:
            self._overview.close()
