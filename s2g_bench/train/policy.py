"""Shipped teachers: ``policies/<name>/`` holds ``model.safetensors``, ``card.json`` and a README.

``card.json`` records the architecture (``model``), the data and training configs, the test
metrics and the command that reproduces them; :func:`load_teacher` rebuilds the network from
it and checks the weights' sha256.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from s2g_bench.errors import CheckpointError
from s2g_bench.io import write_json
from s2g_bench.models.teacher import Teacher, TeacherConfig
from s2g_bench.paths import policies_dir
from s2g_bench.train.cards import render_readme
from s2g_bench.train.checkpoint import load_checkpoint, load_tensors, save_weights


def policy_path(name_or_path: str | Path) -> Path:
    """A policy folder: a path as given, else ``policies/<name>``."""
    p = Path(name_or_path)
    return p if p.is_dir() else policies_dir() / str(name_or_path)


def load_teacher(name_or_path: str | Path) -> Teacher:
    """The teacher stored in a policy folder, or in a training checkpoint's JSON
    (``RUN/ckpt-NNN.json``, to score a run that was not exported), in eval mode.

    Raises:
        CheckpointError: the card, checkpoint or weights are missing or corrupt.
    """
    if str(name_or_path).endswith(".json"):
        path = Path(name_or_path)
        try:
            model_cfg = json.loads(path.read_text())["train_config"]["model"]
        except (OSError, json.JSONDecodeError, KeyError) as exc:
            raise CheckpointError(f"{path}: not a teacher checkpoint ({exc})") from exc
        model = Teacher(TeacherConfig.from_json(model_cfg))
        load_checkpoint(path, model)
        return model.eval()
    folder = policy_path(name_or_path)
    try:
        card = json.loads((folder / "card.json").read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise CheckpointError(f"{folder}: no readable card.json ({exc})") from exc
    model = Teacher(TeacherConfig.from_json(card["model"]))
    weights = load_tensors(folder / "model.safetensors", card.get("weights_sha256"))
    try:
        model.load_state_dict(weights)
    except RuntimeError as exc:
        raise CheckpointError(f"{folder}: weights do not fit the card's model ({exc})") from exc
    return model.eval()


def export_teacher(model: Teacher, folder: Path, card: dict[str, Any]) -> Path:
    """Writes ``model.safetensors`` and ``card.json`` (with the weights' sha256)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    digest = save_weights(folder / "model.safetensors", model)
    params = sum(p.numel() for p in model.parameters())
    write_json(
        folder / "card.json",
        {**card, "model": model.cfg.to_json(), "parameters": params, "weights_sha256": digest},
    )
    return folder


def update_card(folder: Path, fields: dict[str, Any]) -> None:
    """Merges ``fields`` into a policy's ``card.json`` and rewrites its README from the card."""
    folder = Path(folder)
    card = json.loads((folder / "card.json").read_text())
    card.update(fields)
    write_json(folder / "card.json", card)
    (folder / "README.md").write_text(render_readme(card))
