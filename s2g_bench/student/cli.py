"""``s2g-bench train-student``, ``eval-student`` and ``diagnose``."""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from s2g_bench.argtypes import ensure_output_dir, output_dir, positive_int
from s2g_bench.device import add_device_argument

if TYPE_CHECKING:
    from s2g_bench.student.train import StudentTrainConfig
    from s2g_bench.train.recipe import Recipe


def train_config_from_args(args: argparse.Namespace) -> tuple[Recipe, StudentTrainConfig]:
    """The recipe and run config of ``train-student``'s parsed arguments."""
    from s2g_bench.student.train import StudentTrainConfig
    from s2g_bench.train.cli import recipe_from_args

    extra = tuple(
        f"{name}={json.dumps(value)}"
        for name, value in (("teacher", args.teacher), ("speech_samples", args.speech_samples))
        if value is not None
    )
    recipe = recipe_from_args(args, "student", extra)
    config = {**recipe.config, "data": str(args.data), "out": str(args.out)}
    return recipe, StudentTrainConfig.from_json(config)


def _cmd_train(args: argparse.Namespace) -> int:
    from s2g_bench.student.model import Student
    from s2g_bench.student.policy import export_student
    from s2g_bench.student.train import train_student
    from s2g_bench.train.checkpoint import load_checkpoint
    from s2g_bench.train.cli import run_card
    from s2g_bench.train.policy import load_teacher

    recipe, cfg = train_config_from_args(args)
    ensure_output_dir(args.out)  # before training, not after its first epoch
    last = train_student(cfg, progress=not args.quiet, device=args.device)
    if args.export:
        student = Student.from_teacher(load_teacher(cfg.teacher), cfg.model)
        record = load_checkpoint(last, student)
        card = {
            **run_card(recipe, args, cfg.to_json()),
            "speech_samples": cfg.speech_samples,
            "vocabulary_samples": cfg.vocabulary_samples,
            "history": record["history"],
        }
        export_student(student, Path(args.export), cfg.teacher, card)
        print(f"exported {args.export}")
    return 0


def _cmd_eval(args: argparse.Namespace) -> int:
    import torch

    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.device import resolve_device
    from s2g_bench.student.evaluate import evaluate_student, sample_tokens
    from s2g_bench.student.kd import teacher_cls_table
    from s2g_bench.student.policy import load_student
    from s2g_bench.train.policy import load_teacher, policy_path, update_card

    torch.set_num_threads(args.threads)
    student = load_student(args.policy).to(resolve_device(args.device))
    if args.no_shrink:  # the paper's plain subbands, same weights (shrinkage has none)
        student.student_cfg = replace(student.student_cfg, shrink_threshold=0.0)
    card = json.loads((policy_path(args.policy) / "card.json").read_text())
    ds = GraspDataset(args.data, args.split, student.cfg.crop, student.cfg.map_scale, args.limit)
    t_cls = teacher_cls_table(load_teacher(card["teacher"]), ds)
    tokens = sample_tokens(student, ds, args.voice, args.condition, progress=not args.quiet)
    results = {}
    for noise in args.camera_noise:
        result = evaluate_student(student, ds, t_cls, camera_noise=noise, tokens=tokens)
        results[noise] = result["aggregated"]
        print(json.dumps({"camera_noise": noise, **result["aggregated"]}), flush=True)
    if args.update_card and args.no_shrink:
        update_card(policy_path(args.policy), {f"{args.split}_metrics_no_shrink": results})
    elif args.update_card:
        command = (
            f"s2g-bench eval-student --policy {args.policy} --split {args.split} "
            f"--camera-noise {' '.join(args.camera_noise)} --threads {args.threads}"
            + (f" --device {args.device}" if args.device != "cpu" else "")
        )
        update_card(
            policy_path(args.policy),
            {f"{args.split}_metrics": results, "eval_command": command},
        )
    return 0


def _cmd_diagnose(args: argparse.Namespace) -> int:
    import torch

    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.device import resolve_device
    from s2g_bench.speech.speak import CONDITION_NAMES
    from s2g_bench.speech.voices import resolve_voices
    from s2g_bench.student.diagnose import diagnose
    from s2g_bench.student.policy import load_student
    from s2g_bench.train.policy import load_teacher, policy_path

    torch.set_num_threads(args.threads)
    ensure_output_dir(args.out)
    student = load_student(args.policy).to(resolve_device(args.device))
    card = json.loads((policy_path(args.policy) / "card.json").read_text())
    ds = GraspDataset(args.data, args.split, student.cfg.crop, student.cfg.map_scale, args.limit)
    selection = args.voices[0] if len(args.voices) == 1 else args.voices
    voices = resolve_voices(selection) if selection != "none" else []
    conditions = CONDITION_NAMES if args.conditions == ["all"] else args.conditions
    if args.conditions == ["none"]:
        conditions = []
    result = diagnose(
        student,
        load_teacher(card["teacher"]),
        ds,
        Path(args.out),
        voices,
        conditions,
        args.grid_limit,
        progress=not args.quiet,
        trained_on=card["train"].get("voices") or ("joe",),  # the shipped students': joe
    )
    summary = {k: v for k, v in result.items() if k != "grid"}
    print(json.dumps(summary, indent=1))
    return 0


def add_subcommands(sub: argparse._SubParsersAction) -> None:
    """Adds ``train-student``, ``eval-student`` and ``diagnose`` to the parser."""
    from s2g_bench.paths import cache_dir, default_dataset_dir
    from s2g_bench.train.cli import THREADS, add_recipe_arguments

    default_data = str(default_dataset_dir())
    p = sub.add_parser(
        "train-student",
        help="train a Speech2Grasp student from the teacher, from a recipe",
        description="Trains a student from a recipe (recipes/*.toml; the default trains the "
        "shipped speech2grasp). Rerun with the same --out to resume.",
    )
    add_recipe_arguments(p, "speech2grasp", str(cache_dir() / "runs" / "speech2grasp"))
    p.add_argument("--teacher", default=None, help="teacher policy name or folder (recipe's)")
    p.add_argument(
        "--speech-samples", type=positive_int, default=None, help="first N train samples"
    )
    p.set_defaults(func=_cmd_train)

    p = sub.add_parser("eval-student", help="S / U / H and [CLS] cosine of a student")
    p.add_argument("--policy", default="speech2grasp")
    p.add_argument("--data", default=default_data)
    p.add_argument("--split", default="test", choices=["train", "val", "test"])
    p.add_argument("--limit", type=positive_int, default=None, help="first N samples")
    p.add_argument("--voice", default=None, help="voice of the commands (default: joe)")
    p.add_argument("--condition", default=None, help="acoustic condition (default: clean)")
    p.add_argument("--camera-noise", nargs="+", default=["none"], help="none, mild, severe")
    p.add_argument("--threads", type=THREADS, default=2)
    p.add_argument(
        "--no-shrink", action="store_true", help="plain LL, LH, HL: no wavelet shrinkage"
    )
    p.add_argument("--update-card", action="store_true", help="store the figures in card.json")
    add_device_argument(p)
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_eval)

    p = sub.add_parser("diagnose", help="student vs teacher [CLS]: cosine, KDE and t-SNE plots")
    p.add_argument("--policy", default="speech2grasp")
    p.add_argument("--data", default=default_data)
    p.add_argument("--split", default="test", choices=["train", "val", "test"])
    p.add_argument("--limit", type=positive_int, default=None, help="first N samples")
    p.add_argument(
        "--voices",
        nargs="+",
        default=["training", "near", "far"],
        help="voice sets or names (all: every voice); none",
    )
    p.add_argument("--conditions", nargs="+", default=["all"], help="conditions, all or none")
    p.add_argument(
        "--grid-limit", type=positive_int, default=100, help="samples a voice x condition cell"
    )
    p.add_argument(
        "--out",
        type=output_dir,
        default=str(cache_dir() / "diagnose"),
        help="folder for JSON and PNGs",
    )
    p.add_argument("--threads", type=THREADS, default=2)
    add_device_argument(p)
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_diagnose)
