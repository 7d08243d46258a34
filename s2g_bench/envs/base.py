"""A thin Gymnasium base for the tabletop grasping envs, with named hooks.

Subclasses choose the targets and the instruction (``_sample_task``) and how a step's outcome
advances the episode (``_advance``); the base owns the world, rendering, camera noise, ground
truth and grasp execution, checks every action against the action space and keeps the
lifecycle (``reset`` before ``step`` and ``render``, no ``step`` after the episode ended,
nothing after ``close``).
"""

from __future__ import annotations

import string
from typing import Any, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from s2g_bench.envs.actions import action_space, check_action
from s2g_bench.envs.config import MAX_OBJECTS, EnvConfig, make_config
from s2g_bench.envs.lifecycle import Phase, check_call
from s2g_bench.errors import AssetError, ConfigError
from s2g_bench.sim import humanoid
from s2g_bench.sim.catalog import Split, categories
from s2g_bench.sim.grasp_exec import GraspExecutor, GraspOutcome
from s2g_bench.sim.grasp_pose import grasp_from_rectangle, in_image
from s2g_bench.sim.ground_truth import GroundTruth, all_grasps
from s2g_bench.sim.layout import Layout, PlacedObject, Region, sample_layout
from s2g_bench.sim.world import TabletopWorld
from s2g_bench.speech.speak import pad_to

INSTRUCTION_CHARSET = string.ascii_letters + string.digits + " ,.'-"
MIN_VISIBLE_PIXELS = 40  # at 224x224; scaled with the image area
SPEECH_RATE = 16_000  # Hz, the speech observation's sample rate
MAX_DEPTH = 100.0  # metres; the far clipping plane of the scene is nearer
RENDER_SIZE = (480, 360)  # (width, height) pixels of render(): (360, 480, 3) uint8
MAX_TARGET_GRASPS = 16  # rows of info["target_grasps"]; the library's objects have at most 8
_RESAMPLE_TRIES = 20


class TabletopGraspEnv(gym.Env):
    """Base of the S2G envs: a humanoid grasps objects named by a command.

    See the subclasses' docstrings for the task, observation, action and success definitions.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}
    min_objects = 1  # the fewest objects a scene of this env can hold

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ConfigError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.config: EnvConfig = make_config(**{**self._default_kwargs(), **kwargs})
        cfg = self.config
        if cfg.num_objects[0] < self.min_objects:
            least = self.min_objects
            raise ConfigError(
                f"num_objects must be at least {least} for {type(self).__name__} (an integer "
                f"or [min, max] with {least} <= min <= max <= {MAX_OBJECTS}), "
                f"got {list(cfg.num_objects)}"
            )
        self._phase: Phase = "new"
        self.world = TabletopWorld(cfg.width, cfg.height, cfg.settle_time)
        self.executor = GraspExecutor(self.world, cfg.hold_time, cfg.lift_threshold)
        self.categories = categories(cast(Split, cfg.object_split))  # EnvConfig validated it
        w, h = cfg.width, cfg.height
        self.observation_space = spaces.Dict(
            {
                "rgb": spaces.Box(0, 255, (h, w, 3), np.uint8),
                "depth": spaces.Box(0.0, MAX_DEPTH, (h, w), np.float32),
                "intrinsics": spaces.Box(0.0, 1e5, (3, 3), np.float32),
                "instruction": spaces.Text(256, charset=INSTRUCTION_CHARSET),
            }
        )
        self._speech = None
        if cfg.speech:
            from s2g_bench.speech.speak import SpeechSampler

            self._speech = SpeechSampler(cfg.voices, cfg.acoustic_condition)
            self.max_speech_samples = int(round(cfg.max_speech_seconds * SPEECH_RATE))
            self.observation_space["speech"] = spaces.Box(
                -1.0, 1.0, (self.max_speech_samples,), np.float32
            )
            self.observation_space["speech_length"] = spaces.Box(
                0, self.max_speech_samples, (), np.int64
            )
        self.action_space = action_space(w, h)
        self.targets: tuple[str, ...] = ()  # body names, in command order
        self.target_parts: tuple[str, ...] = ()
        self.instruction = ""
        self.voice, self.acoustic_condition, self.speech_seed = "", "", 0
        self._speech_obs: tuple[np.ndarray, int] | None = None
        self.step_index = 0
        self.results: list[dict[str, Any]] = []
        self._noise_rng = np.random.default_rng(0)
        self._ground_truth: list[GroundTruth] = []
        self._obs_cache: tuple[np.ndarray, np.ndarray] | None = None

    # --- hooks ------------------------------------------------------------------------------
    def _default_kwargs(self) -> dict[str, Any]:
        """Kwargs a subclass defaults differently from :func:`make_config`."""
        return {}

    def _num_targets(self, rng: np.random.Generator) -> int:
        raise NotImplementedError

    def _sample_task(self, layout: Layout, rng: np.random.Generator) -> None:
        """Sets ``targets``, ``target_parts`` and ``instruction`` for a loaded layout."""
        raise NotImplementedError

    def _sample_scene(self, rng: np.random.Generator) -> Layout:
        cfg = self.config
        lo, hi = cfg.num_objects
        need = self._num_targets(rng)
        count = int(rng.integers(max(lo, need), hi + 1))
        ws = humanoid.WORKSPACE
        region = Region(ws.x, ws.y)
        table = Region((ws.x[0] - 0.10, ws.x[1] + 0.10), (ws.y[0] - 0.10, ws.y[1] + 0.10))
        return sample_layout(rng, self.categories, count, region, table, humanoid.TABLE_HEIGHT)

    def evaluate(self, outcome: GraspOutcome) -> dict[str, Any]:
        """Success flags of one attempt, under stable names."""
        return {"success": outcome.success, "failure_reason": outcome.failure_reason}

    # --- gymnasium API ----------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        check_call(self._phase, "reset")
        super().reset(seed=seed)
        rng = self.np_random
        self._noise_rng = np.random.default_rng(int(rng.integers(2**63)))
        min_pixels = MIN_VISIBLE_PIXELS * self.config.width * self.config.height / 224**2
        for _ in range(_RESAMPLE_TRIES):
            layout = self._sample_scene(rng)
            self.world.load(layout)
            self._refresh_ground_truth()
            if all(gt.pixels >= min_pixels for gt in self._ground_truth):
                self._sample_task(layout, rng)
                if all(self._gt_of(t).rects.shape[0] for t in self.targets):
                    break
        else:
            raise RuntimeError("no scene with every object visible in 20 draws; check the camera")
        self.speech_seed = int(rng.integers(2**31))
        self._speech_obs = None
        if self._speech is not None:
            wave, _, self.voice, self.acoustic_condition = self._speech.speak(
                self.instruction, self.speech_seed
            )
            self._speech_obs = pad_to(np.clip(wave, -1.0, 1.0), self.max_speech_samples)
        self.step_index = 0
        self.results = []
        self._phase = "running"
        return self._get_obs(), self._get_info()

    def step(self, action):
        check_call(self._phase, "step")
        action = check_action(action, self.action_space)
        target = self.targets[self._target_index()]
        outcome = self._attempt(action, target)
        scored = outcome.held[0] if outcome.success else target  # success holds one target
        result = {
            "target": self._category(scored),
            **self.evaluate(outcome),
            "grasped_object": ",".join(self._category(n) for n in outcome.held),
            "arm": outcome.arm,
        }
        self.results.append(result)
        terminated = self._advance(outcome)
        if terminated:
            self._phase = "ended"
        self.world.go_home()
        self.world.step_for(0.1)
        self._refresh_ground_truth()
        info = self._get_info()
        info.update(result)
        info["sim_time"] = outcome.sim_time
        info["outcome"] = outcome
        return self._get_obs(), float(outcome.success), terminated, False, info

    def _advance(self, outcome: GraspOutcome) -> bool:
        """Moves the episode on after an attempt; returns whether it terminated."""
        self.step_index += 1
        return True

    def _target_index(self) -> int:
        """Index in ``targets`` of the target the next attempt is for (``info["target"]``)."""
        return min(self.step_index, len(self.targets) - 1)

    def render(self):
        """The third-person view, ``(360, 480, 3)`` uint8, with ``render_mode="rgb_array"``."""
        check_call(self._phase, "render")
        if self.render_mode == "rgb_array":
            return self.world.render_overview(*RENDER_SIZE)
        return None

    def close(self) -> None:
        """Frees the renderers; the env cannot be used afterwards (closing twice is fine)."""
        if self._phase != "closed":
            self.world.close()
        self._phase = "closed"

    # --- helpers ----------------------------------------------------------------------------
    def _attempt(self, action: np.ndarray, target: str) -> GraspOutcome:
        cfg = self.config
        if not in_image(action, cfg.width, cfg.height):
            return GraspOutcome(False, "outside_image")
        _, depth = self._render()
        grasp = grasp_from_rectangle(
            action,
            depth,
            self.world.camera(),
            humanoid.TABLE_HEIGHT,
            humanoid.GRIPPER_MAX_OPENING,
        )
        if grasp is None:
            return GraspOutcome(False, "no_surface")
        return self.executor.execute(grasp, target)

    def _objects(self) -> tuple[PlacedObject, ...]:
        """The loaded layout's objects (``reset`` loads one before anything reads them)."""
        assert self.world.layout is not None, "reset() the env first"
        return self.world.layout.objects

    def all_ground_truth(self) -> list[tuple[str, GroundTruth]]:
        """``(category, ground truth)`` of every object on the table, in layout order."""
        objects = self._objects()
        return [(o.category, gt) for o, gt in zip(objects, self._ground_truth, strict=True)]

    def _category(self, body_name: str) -> str:
        return next(o.category for o in self._objects() if o.name == body_name)

    def _gt_of(self, body_name: str) -> GroundTruth:
        index = [o.name for o in self._objects()].index(body_name)
        return self._ground_truth[index]

    def _refresh_ground_truth(self) -> None:
        self._obs_cache = None
        mask = self.world.object_mask()
        self._ground_truth = all_grasps(self.world, self.world.camera(), mask)

    def _render(self) -> tuple[np.ndarray, np.ndarray]:
        if self._obs_cache is None:
            self._obs_cache = self.world.observe()
        return self._obs_cache

    def _get_obs(self) -> dict[str, Any]:
        rgb, depth = self._render()
        if self.config.camera_noise is not None:
            rgb = self.config.camera_noise.apply(rgb, self._noise_rng)
        obs = {  # fresh arrays each call: callers may keep or modify what they get
            "rgb": rgb.copy(),
            "depth": depth.copy(),
            "intrinsics": self.world.camera().intrinsics,
            "instruction": self.instruction,
        }
        if self._speech_obs is not None:
            obs["speech"] = self._speech_obs[0].copy()
            obs["speech_length"] = np.array(self._speech_obs[1], np.int64)
        return obs

    def _get_info(self) -> dict[str, Any]:
        i = self._target_index()
        target = self.targets[i]
        gt = self._gt_of(target)
        return {
            "target": self._category(target),
            "target_part": self.target_parts[i],
            # (MAX_TARGET_GRASPS, 5), the first target_grasps_count rows valid, zeros after (a
            # zero-width rectangle is outside the action space): a fixed shape that vector envs
            # stack and Gymnasium's checker compares.
            "target_grasps": self._padded(gt.rects, target),
            "target_grasps_count": int(gt.rects.shape[0]),
            "target_grasp_parts": gt.parts,
            "objects": [o.category for o in self._objects()],
            "voice": self.voice,
            "acoustic_condition": self.acoustic_condition,
            "speech_seed": self.speech_seed,
            # Every object's visible ground truth, by category: rects (K, 5) and part names.
            "object_grasps": {
                o.category: (gt.rects, gt.parts)
                for o, gt in zip(self._objects(), self._ground_truth, strict=True)
            },
        }

    def _padded(self, rects: np.ndarray, target: str) -> np.ndarray:
        """(K, 5) rectangles as (MAX_TARGET_GRASPS, 5) float32, zeros after the K valid rows."""
        if rects.shape[0] > MAX_TARGET_GRASPS:
            raise AssetError(
                f"{self._category(target)} shows {rects.shape[0]} ground-truth grasps, more than "
                f"the {MAX_TARGET_GRASPS} rows of info['target_grasps']"
            )
        out = np.zeros((MAX_TARGET_GRASPS, 5), np.float32)
        out[: rects.shape[0]] = rects
        return out
