"""The envs' lifecycle: ``reset`` before ``step`` and ``render``, no ``step`` after the episode
ended, nothing after ``close``; each misuse raises an error that says what to call.

The errors are :class:`~s2g_bench.errors.S2GError` and also Gymnasium's own lifecycle errors
(``gymnasium.error.ResetNeeded``, ``gymnasium.error.ClosedEnvironmentError``), so a caller can
catch either.
"""

from __future__ import annotations

from typing import Literal

import gymnasium as gym

from s2g_bench.errors import S2GError

Phase = Literal["new", "running", "ended", "closed"]  # new -> running <-> ended; closed at any time


class ResetNeededError(S2GError, gym.error.ResetNeeded):
    """``step()`` or ``render()`` before ``reset()``, or ``step()`` after the episode ended."""


class EnvClosedError(S2GError, gym.error.ClosedEnvironmentError):
    """``reset()``, ``step()`` or ``render()`` after ``close()``."""


def check_call(phase: Phase, call: Literal["reset", "step", "render"]) -> None:
    """Raises unless ``call`` is allowed in ``phase``."""
    if phase == "closed":
        raise EnvClosedError(f"{call}() called after close(); make a new env with gym.make(...)")
    if phase == "new" and call != "reset":
        raise ResetNeededError(f"{call}() called before reset(); call reset(seed=...) first")
    if phase == "ended" and call == "step":
        raise ResetNeededError(
            "step() called after the episode ended (terminated=True); call reset() to start a "
            "new episode"
        )
