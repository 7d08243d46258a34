"""Shipped students: ``policies/<name>/`` holds the trained part of the network and a card.

A student is its teacher plus a projector and adapted first layers, so ``model.safetensors``
stores only :meth:`~s2g_bench.student.model.Student.trained_state` (about 1 MB) and the card
names the teacher policy and the sha256 of the teacher weights it was trained from; loading
refuses a teacher whose weights have changed since.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from s2g_bench.errors import CheckpointError
from s2g_bench.io import write_json
from s2g_bench.student.model import Student, StudentConfig
from s2g_bench.train.checkpoint import load_tensors, save_tensor_file
from s2g_bench.train.policy import load_teacher, policy_path


def _card(folder: Path) -> dict[str, Any]:
    try:
        return json.loads((folder / "card.json").read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise CheckpointError(f"{folder}: no readable card.json ({exc})") from exc


def load_student(name_or_path: str | Path) -> Student:
    """The student stored in a policy folder, on top of its teacher, in eval mode.

    Raises:
        CheckpointError: the card, weights or teacher are missing, corrupt or do not match.
    """
    folder = policy_path(name_or_path)
    card = _card(folder)
    teacher_folder = policy_path(card["teacher"])
    teacher_card = _card(teacher_folder)
    if teacher_card.get("weights_sha256") != card["teacher_sha256"]:
        raise CheckpointError(
            f"{folder}: trained from teacher weights {card['teacher_sha256'][:12]}, but "
            f"{teacher_folder} now holds {str(teacher_card.get('weights_sha256'))[:12]}; "
            "retrain the student (see its card)"
        )
    student = Student.from_teacher(
        load_teacher(teacher_folder), StudentConfig.from_json(card["student"])
    )
    weights = load_tensors(folder / "model.safetensors", card.get("weights_sha256"))
    expected = set(student.trained_state())
    if set(weights) != expected:
        raise CheckpointError(f"{folder}: weights do not fit the card's student")
    student.load_state_dict(weights, strict=False)
    return student.eval()


def export_student(student: Student, folder: Path, teacher: str, card: dict[str, Any]) -> Path:
    """Writes the trained part (``model.safetensors``) and ``card.json``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    digest = save_tensor_file(folder / "model.safetensors", student.trained_state())
    teacher_card = _card(policy_path(teacher))
    trained = sum(p.numel() for p in student.parameters() if p.requires_grad)
    write_json(
        folder / "card.json",
        {
            **card,
            "kind": "student",
            "modality": "speech",
            "loader": "s2g_bench.policies.student_policy:load",
            "teacher": teacher,
            "teacher_sha256": teacher_card["weights_sha256"],
            "student": student.student_cfg.to_json(),
            "trained_parameters": trained,
            "weights_sha256": digest,
        },
    )
    return folder
