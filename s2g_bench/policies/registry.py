"""Policies by name: ``policies/<name>/card.json`` names its loader, ``"module:function"``.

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

Every policy, shipped or new, is loaded the one way: the loader its card names is called with
``(name, folder, card)`` and returns a :class:`~s2g_bench.policies.base.GraspPolicy`, so a new
policy is a new folder rather than a code change here. Folders whose card names no loader (the
teachers, which the policies above load by name) are networks, not policies.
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
    """The folders under ``policies/`` whose card names a ``loader``, sorted."""
    folder = policies_dir()
    if not folder.is_dir():
        return ()
    cards = ((path.parent.name, _read(path)) for path in sorted(folder.glob("*/card.json")))
    return tuple(name for name, card in cards if card and "loader" in card)


def check_known(name: str) -> None:
    """Raises :class:`UnknownObjectError` listing the known names if ``name`` is not one."""
    if name not in known_policies():
        raise UnknownObjectError(f"unknown policy {name!r}; known: {', '.join(known_policies())}")


def read_card(name: str) -> dict[str, Any]:
    """The ``card.json`` of policy ``name``.

    Raises:
        UnknownObjectError: ``name`` is not a known policy (the known ones are listed).
    """
    check_known(name)
    card = _read(_card_path(name))
    if card is None:  # removed or broken since known_policies read it
        raise PolicyUnavailableError(f"policy {name!r}: {_card_path(name)} is no longer readable")
    return card


def _loader(name: str, card: dict[str, Any]) -> Loader:
    spec = card.get("loader")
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
        PolicyUnavailableError: its loader's code is missing or returns no policy.
    """
    card = read_card(name)
    policy = _loader(name, card)(name, _card_path(name).parent, card)
    if not isinstance(policy, GraspPolicy):
        raise PolicyUnavailableError(f"policy {name!r}: its loader returned {type(policy)!r}")
    return policy
