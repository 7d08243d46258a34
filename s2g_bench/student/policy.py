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
            "teacher": teacher,
            "teacher_sha256": teacher_card["weights_sha256"],
            "student": student.student_cfg.to_json(),
            "trained_parameters": trained,
            "weights_sha256": digest,
        },
    )
    return folder


def _f(x: Any) -> str:
    return f"{x:.3f}" if isinstance(x, float) else str(x)


NOISE_ORDER = ("none", "mild", "severe")


def _front_end(s: dict[str, Any]) -> str:
    if not s["use_dwt"]:
        return "RGB (no DWT)"
    shrink = s.get("shrink_threshold", 0.0)
    if not shrink:
        return "Haar LL, LH, HL subbands (HH discarded)"
    return (
        f"Haar LL, LH, HL subbands (HH discarded), soft-thresholded at {shrink:g} x the HH noise "
        f"level, LL through {s.get('shrink_ll_levels', 0)} more levels"
    )


def _by_noise(metrics: dict[str, Any]) -> list[tuple[str, Any]]:
    return sorted(
        metrics.items(), key=lambda kv: NOISE_ORDER.index(kv[0]) if kv[0] in NOISE_ORDER else 9
    )


def _projector(s: dict[str, Any]) -> str:
    mlp = f"an MLP projector with a skip (hidden {s['projector_hidden']})"
    n = s.get("projector_mixing", 0)
    if not n:
        return mlp
    return f"{n} token-mixing self-attention block{'s' * (n > 1)} and {mlp}"


def render_student_readme(card: dict[str, Any]) -> str:
    """A human-readable student card from ``card.json`` (the JSON is the source of truth)."""
    t, s = card["train"], card["student"]
    lines = [
        f"# {card['name']}",
        "",
        card.get("description", ""),
        "",
        *([f"**Notes.** {card['notes']}", ""] if card.get("notes") else []),
        "## Model",
        f"Teacher `{card['teacher']}` (weights {card['teacher_sha256'][:12]}), frozen except the "
        f"first {s['trained_stages']} encoder stages; Whisper tiny.en tokens ([SUMMARY] + "
        f"{s['k_utter']} [UTTER]) through {_projector(s)} into the teacher's fusion; image "
        f"branch: {_front_end(s)}. "
        f"{card['trained_parameters']:,} trained parameters, stored in `model.safetensors`.",
        "",
        "## Training",
        f"{card['speech_samples']} speech samples (the first of the train split, training voice "
        f"`joe`, augmented on the fly: speed in 1 +- {t.get('speed_perturb', 0)}, "
        f"{t['p_clean']:.0%} left clean) and {card.get('vocabulary_samples', 0)} KD-only "
        f"commands (vocabulary `{t.get('vocabulary', 'none')}`), {t['epochs']} epochs, "
        f"batch {t['batch_size']}, AdamW lr {t['lr']} (first stages x{t['stage_lr_scale']}), lambda_KD {t['kd_weight']} held for "
        f"{t['kd_hold']:.0%} of the steps then linearly to 0, teacher mode `{t['teacher_mode']}`, "
        f"seed {t['seed']}, {t['threads']} CPU thread(s).",
        "",
        "```",
        card.get("command", ""),
        "```",
        "",
    ]
    for row in card.get("history", []):
        v = row["val"]
        lines.append(
            f"- epoch {row['epoch']}: grasp loss {row['grasp_loss']:.4f}, KD loss "
            f"{row['kd_loss']:.4f}, val success {_f(v['success'])}, val cosine "
            f"{_f(v.get('cos_mean'))}, {row['seconds']} s, peak RSS {row['peak_rss_mb']} MB"
        )
    if "test_metrics" in card:
        lines += [
            "",
            "## Test split, clean speech of the training voice",
            "",
            "| camera noise | S | U | H | cosine to teacher [CLS] |",
            "|---|---|---|---|---|",
        ]
        for noise, m in _by_noise(card["test_metrics"]):
            lines.append(
                f"| {noise} | {_f(m['S'])} | {_f(m['U'])} | {_f(m['H'])} | {_f(m.get('cos_mean'))} |"
            )
        for noise, m in _by_noise(card.get("test_metrics_no_shrink", {})):
            lines.append(
                f"| {noise}, plain subbands (`--no-shrink`) | {_f(m['S'])} | {_f(m['U'])} | "
                f"{_f(m['H'])} | {_f(m.get('cos_mean'))} |"
            )
        lines += ["", "```", card.get("eval_command", ""), "```"]
    return "\n".join(lines) + "\n"
