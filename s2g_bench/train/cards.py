"""Policy cards' READMEs, rendered from ``card.json`` (the JSON is the source of truth).

A teacher's card and a student's describe different networks; :func:`render_readme` picks by
the card's ``kind``. The card writer (:func:`~s2g_bench.train.policy.update_card`) lives with
the trainers, so both renderers live here, below the student package: ``student`` imports
``train``, never the other way round.
"""

from __future__ import annotations

from typing import Any


def render_readme(card: dict[str, Any]) -> str:
    """A human-readable README of a policy card (``kind`` ``"student"`` or a teacher)."""
    return student_readme(card) if card.get("kind") == "student" else teacher_readme(card)


def _heard(t: dict[str, Any]) -> str:
    """Which voices a student's training clips are in."""
    if not t.get("voices"):
        return "training voice `joe`"
    return "each command in one voice drawn from " + ", ".join(f"`{v}`" for v in t["voices"])


def _speaker_augment(t: dict[str, Any]) -> str:
    p = t.get("speaker_augment", 0)
    return f"{p:.0%} through a speaker augmentation, " if p else ""


def _sequences(t: dict[str, Any]) -> str:
    p = t.get("sequence_share", 0)
    return f" ({p:.0%} of them two-name sequences)" if p else ""


def _recipe(card: dict[str, Any]) -> str:
    """The sentence naming the card's recipe (``recipes/<name>.toml``), its hash and overrides."""
    recipe = card.get("recipe")
    if not recipe:
        return ""
    said = f"Recipe `recipes/{recipe['name']}.toml` (sha256 {recipe['sha256'][:12]})"
    overrides = recipe.get("overrides")
    return said + (f", overridden by {', '.join(overrides)}." if overrides else ".")


def _fmt(x: Any) -> str:
    return f"{x:.3f}" if isinstance(x, float) else str(x)


def teacher_readme(card: dict[str, Any]) -> str:
    """A teacher's README from its ``card.json``."""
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
        f"weight decay {t['weight_decay']}, mirroring {'on' if t['hflip'] else 'off'}, "
        f"seed {t['seed']}, {t['threads']} CPU thread(s). {_recipe(card)}",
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
    lines += _teacher_test_table(card) + _language_controls(card)
    return "\n".join(lines) + "\n"


def _teacher_test_table(card: dict[str, Any]) -> list[str]:
    """README lines of a teacher card's test metrics, clean and under camera noise."""
    if "test_metrics" not in card:
        return []
    lines = [
        "",
        "## Test split (top-1, IoU > 0.25 and angle within 30 degrees)",
        "",
        "| camera noise | S | U | H | n seen | n unseen |",
        "|---|---|---|---|---|---|",
    ]
    rows = {"none": card["test_metrics"], **card.get("test_metrics_camera_noise", {})}
    for noise, nm in rows.items():
        lines.append(
            f"| {noise} | {_fmt(nm['S'])} | {_fmt(nm['U'])} | {_fmt(nm['H'])} | "
            f"{nm['n_seen']} | {nm['n_unseen']} |"
        )
    return [*lines, "", "```", card.get("eval_command", ""), "```"]


def _language_controls(card: dict[str, Any]) -> list[str]:
    """README lines of a teacher card's language controls (named, ablation, swapped)."""
    if "language_controls" not in card:
        return []
    lc = card["language_controls"]
    lines = [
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
    return [
        *lines,
        f"- another object's instruction ({sw['pairs']} pairs): lands on that object "
        f"{_fmt(sw['on_other_object'])}, stays on the first {_fmt(sw['on_original_object'])}, "
        f"succeeds on the other {_fmt(sw['other_success'])}",
        "",
        "```",
        lc.get("command", ""),
        "```",
    ]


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


def student_readme(card: dict[str, Any]) -> str:
    """A student's README from its ``card.json``."""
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
        f"{card['speech_samples']} speech samples (the first of the train split, "
        f"{_heard(t)}, augmented on the fly: speed in 1 +- {t.get('speed_perturb', 0)}, "
        f"{_speaker_augment(t)}{t['p_clean']:.0%} left clean) and "
        f"{card.get('vocabulary_samples', 0)} KD-only commands over the benchmark's category "
        f"names{_sequences(t)}, {t['epochs']} epochs, "
        f"batch {t['batch_size']}, AdamW lr {t['lr']} (first stages x{t['stage_lr_scale']}), lambda_KD {t['kd_weight']} held for "
        f"{t['kd_hold']:.0%} of the steps then linearly to 0, "
        f"seed {t['seed']}, {t['threads']} CPU thread(s). {_recipe(card)}",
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
            f"{row['kd_loss']:.4f}, val success {_fmt(v['success'])}, val cosine "
            f"{_fmt(v.get('cos_mean'))}, {row['seconds']} s, peak RSS {row['peak_rss_mb']} MB"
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
                f"| {noise} | {_fmt(m['S'])} | {_fmt(m['U'])} | {_fmt(m['H'])} | {_fmt(m.get('cos_mean'))} |"
            )
        for noise, m in _by_noise(card.get("test_metrics_no_shrink", {})):
            lines.append(
                f"| {noise}, plain subbands (`--no-shrink`) | {_fmt(m['S'])} | {_fmt(m['U'])} | "
                f"{_fmt(m['H'])} | {_fmt(m.get('cos_mean'))} |"
            )
        lines += ["", "```", card.get("eval_command", ""), "```"]
    return "\n".join(lines) + "\n"
