"""Where the project's data folders live.

``assets/``, ``tasks/``, ``recipes/`` and ``policies/`` sit at the repository root beside the package (the
project is installed editable, ``pip install -e .``); ``S2G_ROOT`` overrides the root.
"""

import os
from pathlib import Path

from s2g_bench.errors import AssetError


def project_root() -> Path:
    """Returns the repository root that holds ``assets/``, ``tasks/`` and ``policies/``."""
    env = os.environ.get("S2G_ROOT")
    root = Path(env) if env else Path(__file__).resolve().parent.parent
    return root


def asset_path(*parts: str) -> Path:
    """Resolves a file under ``assets/``, raising :class:`AssetError` if it is missing."""
    path = project_root().joinpath("assets", *parts)
    if not path.exists():
        raise AssetError(f"asset not found: {path} (is S2G_ROOT or the checkout complete?)")
    return path


def tasks_dir() -> Path:
    return project_root() / "tasks"


def recipes_dir() -> Path:
    """The shipped policies' training recipes (``recipes/<name>.toml``)."""
    return project_root() / "recipes"


def policies_dir() -> Path:
    return project_root() / "policies"


def cache_dir() -> Path:
    """Folder for generated, never-committed data (speech caches, datasets, recordings)."""
    env = os.environ.get("S2G_CACHE")
    path = Path(env) if env else project_root() / ".cache"
    path.mkdir(parents=True, exist_ok=True)
    return path


def default_dataset_dir() -> Path:
    """The dataset that ``s2g-bench generate`` writes by default and training reads."""
    return cache_dir() / "datasets" / "s2g-grasp-15k"
