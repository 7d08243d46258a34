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
    if card.get("kind") == "student":
        from s2g_bench.student.policy import render_student_readme

        (folder / "README.md").write_text(render_student_readme(card))
    else:
        (folder / "README.md").write_text(render_readme(card))


def _fmt(x: Any) -> str:
    return f"{x:.3f}" if isinstance(x, float) else str(x)


def render_readme(card: dict[str, Any]) -> str:
    """A human-readable card from ``card.json`` (the JSON is the source of truth)."""
    t, d, m = card["train"], card["data"], card["model"]
    lines = [
        f"# {card['name']}",
        "",
        card.get("description", ""),
        "",
        *([f"**Notes.** {card['notes']}", ""] if card.get("notes") else []),
        "## Model",
        f"U-shaped encoder-decoder (widths {m['widths']}), frozen all-MiniLM-L6-v2 tokens, "
        f"ALBEF-style fusion ({m['fusion_layers']} layer{'s' if m['fusion_layers'] > 1 else ''}, "
        f"{m['fusion_heads']} heads) whose [CLS] "
        f"is injected by FiLM into the bottleneck"
        f"{' and after each decoder stage' if m.get('decoder_film') else ''}; "
        f"{'a target-mask head gates the quality map; ' if m.get('mask_head') else ''}"
        f"use_language={m['use_language']}; "
        f"{card['parameters']:,} trained parameters. Input: the 224x224 RGB image cropped to "
        f"{m['crop']} (top, left, height, width); maps at half that resolution.",
        "",
        "## Data",
        f"`s2g-bench generate --size {sum(d['samples'].values())} --seed {d['seed']}` "
        f"(samples {d['samples']}, {d['samples_per_shard']} a shard, objects {d['num_objects']}).",
        "",
        "## Training",
        f"{t['epochs']} epochs, batch {t['batch_size']}, AdamW lr {t['lr']} (warm-up, cosine), "
        f"weight decay {t['weight_decay']}"
        + (
            f" ({t['text_weight_decay']} on the fusions' and FiLMs' weight matrices)"
            if t.get("text_weight_decay") is not None
            else ""
        )
        + f", seed {t['seed']}, {t['threads']} CPU thread(s).",
        "",
        "```",
        card.get("command", ""),
        "```",
        "",
    ]
    for row in card.get("history", []):
        lines.append(
            f"- epoch {row['epoch']}: train loss {row['train_loss']:.4f}, "
            f"val success {_fmt(row['val']['success'])}, {row['seconds']} s"
        )
    if "test_metrics" in card:
        tm = card["test_metrics"]
        lines += [
            "",
            "## Test split (top-1, IoU > 0.25 and angle within 30 degrees)",
            "",
            "| camera noise | S | U | H | n seen | n unseen |",
            "|---|---|---|---|---|---|",
        ]
        rows = {"none": tm, **card.get("test_metrics_camera_noise", {})}
        for noise, nm in rows.items():
            lines.append(
                f"| {noise} | {_fmt(nm['S'])} | {_fmt(nm['U'])} | {_fmt(nm['H'])} | "
                f"{nm['n_seen']} | {nm['n_unseen']} |"
            )
        lines += ["", "```", card.get("eval_command", ""), "```"]
    if "language_controls" in card:
        lc = card["language_controls"]
        lines += [
            "",
            f"## Language controls (test scenes with >= {lc['min_objects']} objects, "
            f"{lc['samples']} samples)",
            "",
            f"- named target: S {_fmt(lc['named']['S'])}, U {_fmt(lc['named']['U'])}",
        ]
        if "nolang" in lc:
            lines.append(
                f"- no-language ablation: S {_fmt(lc['nolang']['S'])}, "
                f"U {_fmt(lc['nolang']['U'])} (seen ratio "
                f"{_fmt(lc['seen_ratio_named_over_nolang'])})"
            )
        sw = lc["swapped"]
        lines += [
            f"- another object's instruction ({sw['pairs']} pairs): lands on that object "
            f"{_fmt(sw['on_other_object'])}, stays on the first {_fmt(sw['on_original_object'])}, "
            f"succeeds on the other {_fmt(sw['other_success'])}",
            "",
            "```",
            lc.get("command", ""),
            "```",
        ]
    return "\n".join(lines) + "\n"
