"""The G1-style humanoid and its tabletop scene: paths, names, layout and the home posture.

The robot (``assets/humanoid/g1_s2g.xml``) stands welded to a stand at the world origin facing
+x; the scene (``assets/scene/tabletop.xml``) includes it and adds the floor, the table, lights
and the ``overview`` camera. Everything a caller needs to address the robot by name lives here,
so no other module hard-codes a joint, actuator, site or camera name.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from s2g_bench.errors import AssetError, ConfigError
from s2g_bench.paths import asset_path

HUMANOID_XML = asset_path("humanoid", "g1_s2g.xml")
SCENE_XML = asset_path("scene", "tabletop.xml")

ARMS: tuple[str, ...] = ("left", "right")
WAIST_JOINTS: tuple[str, ...] = ("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint")
_ARM_JOINT_STEMS = (
    "shoulder_pitch",
    "shoulder_roll",
    "shoulder_yaw",
    "elbow",
    "wrist_roll",
    "wrist_pitch",
    "wrist_yaw",
)
ARM_JOINTS: dict[str, tuple[str, ...]] = {
    arm: tuple(f"{arm}_{stem}_joint" for stem in _ARM_JOINT_STEMS) for arm in ARMS
}
FINGER_JOINTS: dict[str, tuple[str, str]] = {
    arm: (f"{arm}_finger_a_joint", f"{arm}_finger_b_joint") for arm in ARMS
}
GRIPPER_ACTUATOR: dict[str, str] = {arm: f"{arm}_gripper" for arm in ARMS}
GRASP_SITE: dict[str, str] = {arm: f"{arm}_grasp_site" for arm in ARMS}
HAND_BODY: dict[str, str] = {arm: f"{arm}_hand" for arm in ARMS}
PAD_GEOMS: dict[str, tuple[str, str]] = {arm: (f"{arm}_pad_a", f"{arm}_pad_b") for arm in ARMS}

HEAD_CAMERA = "head_rgbd"
HEAD_CAMERA_FOVY = 58.0  # degrees, vertical (RealSense D435 depth FOV is 87 x 58 degrees)
OVERVIEW_CAMERA = "overview"

TABLE_GEOM = "table_top"
TABLE_HEIGHT = 0.74  # metres, world z of the table top

GRIPPER_MAX_OPENING = 0.09  # metres between the pads
GRIPPER_MAX_FORCE = 30.0  # newtons each pad squeezes with when closed on an object
FINGERTIP_OFFSET = 0.02  # metres from the grasp site to the fingertips along the site's +z
PALM_OFFSET = 0.03  # metres from the grasp site back to the palm face along the site's -z
# Largest distance from a shoulder pitch joint to a grasp-site target at which top-down IK
# converged in a sweep over the table (waist leaning); the workspace needs at most 0.59 m.
ARM_REACH = 0.62


@dataclass(frozen=True)
class Workspace:
    """An axis-aligned rectangle on the table top where objects are placed, world frame.

    Attributes:
        x: (min, max) in metres, forward from the robot.
        y: (min, max) in metres, to the robot's left.
    """

    x: tuple[float, float]
    y: tuple[float, float]

    def __post_init__(self) -> None:
        for name, (lo, hi) in (("x", self.x), ("y", self.y)):
            if not lo < hi:
                raise ConfigError(
                    f"Workspace.{name} must be (min, max) with min < max, got {lo, hi}"
                )

    @property
    def center(self) -> np.ndarray:
        """(2,) centre of the rectangle, metres."""
        return np.array([sum(self.x) / 2, sum(self.y) / 2])

    def corners(self) -> np.ndarray:
        """(4, 2) corners (x, y) in metres, counter-clockwise from (x_min, y_min)."""
        (x0, x1), (y0, y1) = self.x, self.y
        return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        """Whether (x, y) lies inside the rectangle shrunk by ``margin`` metres."""
        return (self.x[0] + margin <= x <= self.x[1] - margin) and (
            self.y[0] + margin <= y <= self.y[1] - margin
        )


WORKSPACE = Workspace(x=(0.28, 0.48), y=(-0.20, 0.20))
# Each arm reaches top-down over its own side and a 5 cm band past the middle.
ARM_Y_RANGE: dict[str, tuple[float, float]] = {"left": (-0.05, 0.20), "right": (-0.20, 0.05)}


def top_down_targets(
    nx: int = 5, ny: int = 9, heights: tuple[float, ...] = (0.02, 0.15)
) -> list[tuple[str, np.ndarray, float]]:
    """A grid of top-down reach targets over :data:`WORKSPACE`, each arm on its own side.

    Args:
        nx: Grid points along x (forward).
        ny: Grid points along y, before each arm keeps those in :data:`ARM_Y_RANGE`.
        heights: Target heights above the table top, metres.

    Returns:
        ``(arm, position, yaw)`` triples: position (3,) in the world frame, metres; yaw of
        the gripper about the vertical in radians (0, 45 and 90 degrees).
    """
    xs, ys = np.linspace(*WORKSPACE.x, nx), np.linspace(*WORKSPACE.y, ny)
    targets = []
    for arm in ARMS:
        lo, hi = ARM_Y_RANGE[arm]
        for x in xs:
            for y in ys[(ys >= lo - 1e-9) & (ys <= hi + 1e-9)]:
                for h in heights:
                    for yaw in np.deg2rad([0.0, 45.0, 90.0]):
                        targets.append((arm, np.array([x, y, TABLE_HEIGHT + h]), float(yaw)))
    return targets


def arm_for(y: float) -> str:
    """The arm that grasps at world ``y`` by default: the left arm for y >= 0, else the right."""
    return "left" if y >= 0.0 else "right"


def actuator_for(joint: str) -> str:
    """Name of the position actuator that drives ``joint`` (the joint name without ``_joint``)."""
    if not joint.endswith("_joint"):
        raise ConfigError(f"expected a joint name ending in '_joint', got {joint!r}")
    return joint[: -len("_joint")]


def _arm_posture(arm: str, values: tuple[float, ...]) -> dict[str, float]:
    # values are given for the left arm; the right arm mirrors roll and yaw joints.
    sign = {"left": 1.0, "right": -1.0}[arm]
    mirrored = (1.0, sign, sign, 1.0, sign, 1.0, sign)
    return {j: s * v for j, s, v in zip(ARM_JOINTS[arm], mirrored, values, strict=True)}


# Home: upper arms slightly abducted, forearms turned outward and raised, so both hands sit
# beside the shoulders (about y = +-0.43 m, z = 1.07 m) outside the head camera's view.
_HOME_ARM = (0.0, 0.25, 1.3, -0.4, 0.0, 0.0, 0.0)
HOME_POSTURE: dict[str, float] = {
    **dict.fromkeys(WAIST_JOINTS, 0.0),
    **_arm_posture("left", _HOME_ARM),
    **_arm_posture("right", _HOME_ARM),
    **{j: GRIPPER_MAX_OPENING / 2 for arm in ARMS for j in FINGER_JOINTS[arm]},
}
# Ready: the hand in front of the shoulder pointing down; the IK's seed and posture prior.
_READY_ARM = (-0.5, 0.15, 0.0, 0.5, 0.0, 1.0, 0.0)
READY_POSTURE: dict[str, dict[str, float]] = {arm: _arm_posture(arm, _READY_ARM) for arm in ARMS}


def _load_spec(path) -> mujoco.MjSpec:
    try:
        return mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:  # MuJoCo reports parse errors as ValueError.
        raise AssetError(f"cannot parse {path}: {exc}") from exc


def _compile(spec: mujoco.MjSpec, path) -> mujoco.MjModel:
    try:
        return spec.compile()
    except ValueError as exc:
        raise AssetError(f"cannot compile {path}: {exc}") from exc


def load_scene_spec() -> mujoco.MjSpec:
    """The tabletop scene (robot, floor, table, lights, cameras) as an editable MjSpec."""
    return _load_spec(SCENE_XML)


def load_scene_model() -> mujoco.MjModel:
    """The tabletop scene compiled as it is, without objects."""
    return _compile(load_scene_spec(), SCENE_XML)


def load_humanoid_spec() -> mujoco.MjSpec:
    """The robot alone (no floor or table) as an MjSpec; used by the IK."""
    return _load_spec(HUMANOID_XML)


def load_humanoid_model() -> mujoco.MjModel:
    """The robot alone, compiled."""
    return _compile(load_humanoid_spec(), HUMANOID_XML)


def arm_actuator_ids(model: mujoco.MjModel, arm: str) -> np.ndarray:
    """(10,) actuator ids of ``WAIST_JOINTS + ARM_JOINTS[arm]``, the order of an IK solution."""
    _check_arm(arm)
    return np.array([model.actuator(actuator_for(j)).id for j in WAIST_JOINTS + ARM_JOINTS[arm]])


def gripper_actuator_id(model: mujoco.MjModel, arm: str) -> int:
    """Id of the arm's gripper actuator (ctrl = opening between the pads, metres)."""
    _check_arm(arm)
    return int(model.actuator(GRIPPER_ACTUATOR[arm]).id)


def hand_body_ids(model: mujoco.MjModel, arm: str) -> frozenset[int]:
    """Ids of the bodies of the arm's hand: the palm and both fingers."""
    _check_arm(arm)
    names = (HAND_BODY[arm], f"{arm}_finger_a", f"{arm}_finger_b")
    return frozenset(int(model.body(n).id) for n in names)


def shoulder_position(model: mujoco.MjModel, data: mujoco.MjData, arm: str) -> np.ndarray:
    """(3,) world position of the arm's shoulder pitch joint, metres (needs kinematics run)."""
    _check_arm(arm)
    return data.xanchor[model.joint(ARM_JOINTS[arm][0]).id].copy()


def _check_arm(arm: str) -> None:
    if arm not in ARMS:
        raise ConfigError(f"arm must be one of {ARMS}, got {arm!r}")


def set_home(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """Writes the home posture into ``data.qpos`` and the matching targets into ``data.ctrl``.

    Joint velocities of the robot are zeroed, both grippers are commanded fully open, and
    ``mj_forward`` is run so that site, camera and body poses are current.
    """
    for joint, value in HOME_POSTURE.items():
        jnt = model.joint(joint)
        data.qpos[jnt.qposadr[0]] = value
        data.qvel[jnt.dofadr[0]] = 0.0
        if not joint.startswith(tuple(f"{a}_finger" for a in ARMS)):
            data.ctrl[model.actuator(actuator_for(joint)).id] = value
    for arm in ARMS:
        data.ctrl[model.actuator(GRIPPER_ACTUATOR[arm]).id] = GRIPPER_MAX_OPENING
    mujoco.mj_forward(model, data)
