"""Policies by name: each is a folder whose ``card.json`` names its loader, ``"module:function"``.

========================  =====================================================================
``text-oracle``           the teacher on the true text (no speech at all)
``whisper-cascade``       Whisper tiny.en transcribes (30 s padding, beam 5), the teacher grasps
``whisper-fast-cascade``  Whisper tiny.en on the clip's length, greedy (an efficient Whisper)
``pocketsphinx-cascade``  pocketsphinx (grammar of the commands) transcribes, then the teacher
``speech2grasp``          the speech student (frozen Whisper encoder, projector, DWT front end)
``speech2grasp-nodwt``    the student without the DWT front end
``speech2grasp-50/-75``   students trained on 50% / 75% of the speech samples (data-size ablation)
``speech2grasp-voices``   the student trained on twelve voices and two-name commands (issue 55)
``gt-oracle``             a ground-truth rectangle of the target (perfect perception)
``random``                a seeded random rectangle inside the image
========================  =====================================================================

The folder is found in one of three places, and loaded the same way from each:

* **shipped**: ``policies/<name>/`` (under ``S2G_ROOT`` when set);
* **installed**: an entry point of the group :data:`ENTRY_POINT_GROUP` in any installed
  package, named for the policy, whose value names a function that returns the folder (or the
  folder itself), e.g. ``keyword-teacher = "s2g_keyword_policy:policy_dir"``;
* **added**: :func:`add_policy_dir` (``s2g-bench evaluate --policy-dir DIR``), named for the
  folder; the folder goes on ``sys.path``, so a loader module that lives in it imports.

The loader is called with ``(name, folder, card)`` and returns a
:class:`~s2g_bench.policies.base.GraspPolicy`. A name given by two places is refused
(:class:`PolicyNameClashError`). Folders under ``policies/`` whose card names no loader (the
teachers, which the policies above load by name) are networks, not policies.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from s2g_bench.errors import CheckpointError, ConfigError, UnknownObjectError
from s2g_bench.paths import policies_dir
from s2g_bench.policies.base import GraspPolicy

Loader = Callable[[str, Path, dict[str, Any]], GraspPolicy]
ENTRY_POINT_GROUP = "s2g_bench.policies"
_ADDED: dict[str, Path] = {}  # name -> folder, from add_policy_dir


class PolicyUnavailableError(CheckpointError):
    """A known policy cannot be loaded here: its folder, card or code has not been shipped."""


class PolicyNameClashError(ConfigError):
    """Two places (``policies/``, an entry point, ``--policy-dir``) give the same name."""


def _read(path: Path) -> dict[str, Any] | None:
    try:
        card = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    return card if isinstance(card, dict) else None


def _shipped() -> tuple[str, ...]:
    folder = policies_dir()
    if not folder.is_dir():
        return ()
    cards = ((path.parent.name, _read(path)) for path in sorted(folder.glob("*/card.json")))
    return tuple(name for name, card in cards if card and "loader" in card)


def _entry_points() -> dict[str, importlib.metadata.EntryPoint]:
    """The installed policies' entry points by name; two packages giving one name clash."""
    found: dict[str, importlib.metadata.EntryPoint] = {}
    for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        other = found.setdefault(ep.name, ep)
        if other.value != ep.value:
            raise PolicyNameClashError(
                f"two installed packages name policy {ep.name!r} in entry point group "
                f"{ENTRY_POINT_GROUP!r}: {other.value} and {ep.value}; uninstall one"
            )
    return found


def _origins() -> dict[str, str]:
    """Every known name -> where it comes from; raises on a clash between two places."""
    out = {name: "shipped" for name in _shipped()}
    for name, ep in _entry_points().items():
        if name in out:
            raise PolicyNameClashError(
                f"the installed entry point {name} = {ep.value!r} (group {ENTRY_POINT_GROUP!r}) "
                f"clashes with the shipped policy {name!r} in {policies_dir()}; "
                "rename the entry point"
            )
        out[name] = f"entry point {ep.value}"
    for name, folder in _ADDED.items():
        if name in out:
            raise PolicyNameClashError(
                f"the policy folder {folder} clashes with the {out[name]} policy {name!r}; "
                "rename the folder"
            )
        out[name] = f"folder {folder}"
    return out


def known_policies() -> tuple[str, ...]:
    """The shipped policies (folders under ``policies/`` whose card names a ``loader``), then
    the installed ones (entry points) and the added folders, each group sorted."""
    origins = _origins()
    return tuple(sorted(n for n in origins if origins[n] == "shipped")) + tuple(
        sorted(n for n in origins if origins[n] != "shipped")
    )


def policy_origin(name: str) -> str:
    """Where policy ``name`` comes from: ``"shipped"``, ``"entry point MODULE:ATTR"`` or
    ``"folder PATH"`` (an added one)."""
    check_known(name)
    return _origins()[name]


def check_known(name: str) -> None:
    """Raises :class:`UnknownObjectError` listing the known names if ``name`` is not one."""
    known = known_policies()
    if name not in known:
        raise UnknownObjectError(f"unknown policy {name!r}; known: {', '.join(known)}")


def _folder(name: str) -> Path:
    """The folder holding the card of the known policy ``name``."""
    if name in _ADDED:
        return _ADDED[name]
    ep = _entry_points().get(name)
    if ep is None:
        return policies_dir() / name
    where = f"policy {name!r} (entry point {ep.value})"
    try:
        target = ep.load()
        folder = Path(target() if callable(target) else target)
    except (ImportError, AttributeError) as exc:
        raise PolicyUnavailableError(f"{where} does not load: {exc}") from exc
    if not (folder / "card.json").is_file():
        raise PolicyUnavailableError(f"{where}: {folder} holds no card.json")
    return folder


def read_card(name: str) -> dict[str, Any]:
    """The ``card.json`` of policy ``name``.

    Raises:
        UnknownObjectError: ``name`` is not a known policy (the known ones are listed).
        PolicyUnavailableError: its card cannot be read (or its entry point does not load).
    """
    check_known(name)
    path = _folder(name) / "card.json"
    card = _read(path)
    if card is None:  # removed or broken since known_policies read it, or an installed one's
        raise PolicyUnavailableError(f"policy {name!r}: {path} is not a readable JSON object")
    return card


def add_policy_dir(folder: str | Path) -> str:
    """Makes the policy in ``folder`` known under the folder's name, for this process.

    Its ``card.json`` names the loader as a shipped policy's does; the folder is appended to
    ``sys.path``, so the loader may live in a module of the folder (``"my_policy:load"`` for
    ``folder/my_policy.py``). Adding the same folder again is a no-op.

    Returns:
        The policy's name.

    Raises:
        ConfigError: no such folder, or no card naming a ``loader`` in it.
        PolicyNameClashError: a shipped, installed or other added policy has that name.
    """
    path = Path(folder).expanduser().resolve()
    card = _read(path / "card.json") if path.is_dir() else None
    if card is None or not isinstance(card.get("loader"), str):
        raise ConfigError(
            f"policy folder {folder}: expected a folder whose card.json names its loader "
            '("loader": "module:function")'
        )
    name = path.name
    if _ADDED.get(name) == path:
        return name
    origins = _origins()
    if name in origins:
        raise PolicyNameClashError(
            f"the policy folder {path} clashes with the {origins[name]} policy {name!r}; "
            "rename the folder"
        )
    _ADDED[name] = path
    if str(path) not in sys.path:
        sys.path.append(str(path))
    return name


def added_policy_dirs() -> tuple[Path, ...]:
    """The folders :func:`add_policy_dir` added in this process, in order (for workers)."""
    return tuple(_ADDED.values())


def remove_policy_dir(name: str) -> None:
    """Forgets an added policy (its folder stays on ``sys.path``)."""
    _ADDED.pop(name, None)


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
    _check_module_source(name, module_name, module)
    if not hasattr(module, func):
        raise PolicyUnavailableError(f"policy {name!r}: {module_name} has no {func}()")
    return getattr(module, func)


def _check_module_source(name: str, module_name: str, module: Any) -> None:
    """An added folder's own module must not be shadowed by one imported from elsewhere."""
    folder = _ADDED.get(name)
    top = module_name.split(".", 1)[0]
    if folder is None or not ((folder / f"{top}.py").is_file() or (folder / top).is_dir()):
        return
    top_module = sys.modules.get(top, module)
    where = getattr(top_module, "__file__", None) or ""
    if where and not Path(where).resolve().is_relative_to(folder):
        raise PolicyUnavailableError(
            f"policy {name!r}: its loader module {top!r} is imported from {where}, not from "
            f"{folder}; rename the module"
        )


def check_available(name: str) -> dict[str, Any]:
    """The card of ``name`` once its loader imports; raises as :func:`read_card` otherwise."""
    card = read_card(name)
    _loader(name, card)
    return card


def load_policy(name: str) -> GraspPolicy:
    """Loads policy ``name`` from its folder (shipped, installed or added).

    Raises:
        UnknownObjectError: ``name`` is not a known policy.
        PolicyUnavailableError: its loader's code is missing or returns no policy.
        ConfigError: the policy's modality is not the one its card gives.
    """
    card = read_card(name)
    policy = _loader(name, card)(name, _folder(name), card)
    if not isinstance(policy, GraspPolicy):
        raise PolicyUnavailableError(f"policy {name!r}: its loader returned {type(policy)!r}")
    if card.get("modality", policy.modality) != policy.modality:
        raise ConfigError(
            f"policy {name!r}: its card says modality {card['modality']!r}, its loader built "
            f"a {policy.modality!r} policy"
        )
    return policy
