"""Policies by name: ``policies/<name>/card.json`` plus the loader the registry names for it.

=======================  ======================================================================
``text-oracle``          the teacher on the true text (no speech at all)
``whisper-cascade``      Whisper tiny.en transcribes, the teacher grasps on the transcript
``pocketsphinx-cascade`` pocketsphinx (grammar of the commands) transcribes, then the teacher
``speech2grasp``         the speech student (frozen Whisper encoder, projector, DWT front end)
``speech2grasp-nodwt``   the student without the DWT front end
``speech2grasp-50/-75``  students trained on 50% / 75% of the speech samples (data-size ablation)
``gt-oracle``            a ground-truth rectangle of the target (perfect perception)
``random``               a seeded random rectangle inside the image
=======================  ======================================================================

A folder under ``policies/`` whose card names a ``"loader"`` (``"module:function"``) is a policy
too, so a new policy is a new folder rather than a code change here.
"""

from __future__ import annotations

import importlib
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from s2g_bench.errors import CheckpointError, UnknownObjectError
from s2g_bench.paths import policies_dir
from s2g_bench.policies.base import GraspPolicy

_TEACHER = "s2g_bench.policies.teacher_policies"
_SIMPLE = "s2g_bench.policies.simple"
_STUDENT = "s2g_bench.policies.student_policy:load"

REGISTRY: dict[str, str] = {
    "text-oracle": f"{_TEACHER}:load",
    "whisper-cascade": f"{_TEACHER}:load",
    "pocketsphinx-cascade": f"{_TEACHER}:load",
    "speech2grasp": _STUDENT,
    "speech2grasp-nodwt": _STUDENT,
    "speech2grasp-50": _STUDENT,
    "speech2grasp-75": _STUDENT,
    "gt-oracle": f"{_SIMPLE}:load",
    "random": f"{_SIMPLE}:load",
}

Loader = Callable[[str, Path, dict[str, Any]], GraspPolicy]


class PolicyUnavailableError(CheckpointError):
    """A known policy cannot be loaded here: its folder, card or code has not been shipped."""


def _card_path(name: str) -> Path:
    return policies_dir() / name / "card.json"


def _read(path: Path) -> dict[str, Any] | None:
    try:
        card = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    return card if isinstance(card, dict) else None


def known_policies() -> tuple[str, ...]:
    """Registry names, then folders whose card names its own ``loader``, sorted."""
    extra = []
    folder = policies_dir()
    if folder.is_dir():
        for path in sorted(folder.glob("*/card.json")):
            card = _read(path)
            if card and "loader" in card and path.parent.name not in REGISTRY:
                extra.append(path.parent.name)
    return (*REGISTRY, *extra)


def check_known(name: str) -> None:
    """Raises :class:`UnknownObjectError` listing the known names if ``name`` is not one."""
    if name not in known_policies():
        raise UnknownObjectError(f"unknown policy {name!r}; known: {', '.join(known_policies())}")


def read_card(name: str) -> dict[str, Any]:
    """The ``card.json`` of policy ``name``.

    Raises:
        UnknownObjectError: ``name`` is not a known policy.
        PolicyUnavailableError: the folder or its card is missing or unreadable.
    """
    check_known(name)
    path = _card_path(name)
    card = _read(path)
    if card is None:
        raise PolicyUnavailableError(
            f"policy {name!r} is not available: {path} is missing or not a JSON object "
            "(has it been trained and shipped yet?)"
        )
    return card


def _loader(name: str, card: dict[str, Any]) -> Loader:
    spec = card.get("loader") or REGISTRY.get(name)
    if not isinstance(spec, str) or ":" not in spec:
        raise PolicyUnavailableError(f"policy {name!r}: no loader 'module:function' ({spec!r})")
    module_name, func = spec.split(":", 1)
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name and module_name.startswith(exc.name):  # the loader's own module is absent
            raise PolicyUnavailableError(
                f"policy {name!r} is not available: its code {module_name} is not installed yet"
            ) from exc
        raise
    if not hasattr(module, func):
        raise PolicyUnavailableError(f"policy {name!r}: {module_name} has no {func}()")
    return getattr(module, func)


def check_available(name: str) -> dict[str, Any]:
    """The card of ``name`` once its loader imports; raises as :func:`read_card` otherwise."""
    card = read_card(name)
    _loader(name, card)
    return card


def load_policy(name: str) -> GraspPolicy:
    """Loads policy ``name`` from ``policies/<name>/``.

    Raises:
        UnknownObjectError: ``name`` is not a known policy.
        PolicyUnavailableError: it is known but not shipped (no folder, card or code).
    """
    card = read_card(name)
    policy = _loader(name, card)(name, _card_path(name).parent, card)
    if not isinstance(policy, GraspPolicy):
        raise PolicyUnavailableError(f"policy {name!r}: its loader returned {type(policy)!r}")
    return policy
