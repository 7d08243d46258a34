"""Rerun recordings of benchmark episodes: the env's own log plus what the policy decided.

On top of :class:`~s2g_bench.viz.recorder.RerunRecorder`'s entities (``camera/rgb``,
``camera/grasp/ground_truth``, ``camera/grasp/executed``, ``world/...`` with the reach over
``sim_time``, ``outcome``), each step logs ``policy/transcript`` (what a cascade heard, beside
the true ``command``), ``camera/grasp/predicted`` (the policy's rectangle) and
``policy/maps/quality`` and ``policy/maps/width`` (its predicted maps, over its crop).
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np

from s2g_bench.policies.base import PolicyOutput
from s2g_bench.viz.recorder import RerunRecorder, rect_strips


def _gray(x: np.ndarray) -> np.ndarray:
    """(h, w) float -> (h, w) uint8 scaled to its own range (maps have no fixed scale)."""
    lo, hi = float(np.min(x)), float(np.max(x))
    return (
        np.zeros(x.shape, np.uint8) if hi <= lo else ((x - lo) / (hi - lo) * 255).astype(np.uint8)
    )


class PolicyRecorder(RerunRecorder):
    """Records one episode of ``env`` to ``out_dir/episode_<index>.rrd``.

    Args:
        env: An S2G env (the recorder never closes it: the caller reuses it).
        out_dir: Folder for the file.
        index: The episode's number in the suite (names the file).
    """

    def __init__(self, env: gym.Env, out_dir: str | Path, index: int) -> None:
        super().__init__(env, out_dir)
        self.episode = index - 1  # reset() counts up to ``index``

    def log_policy(self, policy: str, out: PolicyOutput) -> None:
        """Logs a policy's decision at the current step, before the env executes it."""
        rr, rec = self.rr, self._rec
        if rec is None:
            return
        heard = out.transcript if out.transcript is not None else "(reads no speech)"
        rec.log("policy/transcript", rr.TextDocument(f"{policy} heard: {heard}"))
        rec.log(
            "camera/grasp/predicted",
            rr.LineStrips2D(rect_strips(out.rect), colors=[60, 140, 255], radii=1.0),
        )
        if out.maps is not None:
            rec.log("policy/maps/quality", rr.Image(_gray(out.maps[0])))
            rec.log("policy/maps/width", rr.Image(_gray(out.maps[3])))

    def release(self) -> None:
        """Ends the recording and stops the env's trajectory sampling; the env stays open."""
        self._finish()
        self.base.executor.record_every = 0
