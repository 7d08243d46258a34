"""``s2g-bench train-student``, ``eval-student`` and ``diagnose``."""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from s2g_bench.student.train import StudentTrainConfig


def train_config_from_args(args: argparse.Namespace) -> StudentTrainConfig:
    """The run's config from ``train-student``'s parsed arguments (each shipped card's command
    is tested to give that card's config)."""
    from s2g_bench.student.model import StudentConfig
    from s2g_bench.student.train import StudentTrainConfig

    model_cfg = StudentConfig(
        use_dwt=not args.no_dwt,
        shrink_threshold=args.shrink_threshold,
        shrink_ll_levels=args.shrink_ll_levels,
        k_utter=args.k_utter,
        projector_mixing=args.projector_mixing,
    )
    return StudentTrainConfig(
        data=str(args.data),
        out=str(args.out),
        teacher=args.teacher,
        model=model_cfg,
        speech_samples=args.speech_samples,
        epochs=args.epochs,
        batch_size=args.batch_size,
        lr=args.lr,
        stage_lr_scale=args.stage_lr_scale,
        kd_weight=args.kd_weight,
        kd_hold=args.kd_hold,
        map_kd_weight=args.map_kd_weight,
        query_kd_weight=args.query_kd_weight,
        kd_center=args.kd_center,
        teacher_mode=args.teacher_mode,
        speed_perturb=args.speed_perturb,
        vocabulary_share=args.vocabulary_share,
        vocabulary=args.vocabulary,
        seed=args.seed,
        threads=args.threads,
    )


def _cmd_train(args: argparse.Namespace) -> int:
    from s2g_bench.data.dataset import load_data_config
    from s2g_bench.student.model import Student
    from s2g_bench.student.policy import export_student
    from s2g_bench.student.train import train_student
    from s2g_bench.train.checkpoint import load_checkpoint
    from s2g_bench.train.policy import load_teacher

    cfg = train_config_from_args(args)
    model_cfg = cfg.model
    last = train_student(cfg, progress=not args.quiet)
    if args.export:
        student = Student.from_teacher(load_teacher(args.teacher), model_cfg)
        record = load_checkpoint(last, student)
        card = {
            "name": Path(args.export).name,
            "description": (
                "Speech2Grasp: the teacher hearing Whisper tiny.en tokens through a trained "
                + ("token-mixing " if model_cfg.projector_mixing else "")
                + "MLP projector, "
                + (
                    "its image branch fed the DWT subbands LL, LH, HL."
                    if model_cfg.use_dwt
                    else "its image branch fed RGB (the no-DWT ablation)."
                )
            ),
            "data": load_data_config(args.data).to_json(),
            "train": cfg.to_json(),
            "speech_samples": cfg.speech_samples,
            "vocabulary_samples": cfg.vocabulary_samples,
            "history": record["history"],
            "command": " ".join(["s2g-bench", *(a for a in sys.argv[1:] if a != "--quiet")]),
        }
        export_student(student, Path(args.export), args.teacher, card)
        print(f"exported {args.export}")
    return 0


def _cmd_eval(args: argparse.Namespace) -> int:
    import torch

    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.student.evaluate import evaluate_student, sample_tokens
    from s2g_bench.student.policy import load_student
    from s2g_bench.student.train import teacher_cls_table
    from s2g_bench.train.policy import load_teacher, policy_path, update_card

    torch.set_num_threads(args.threads)
    student = load_student(args.policy)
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
        )
        update_card(
            policy_path(args.policy),
            {f"{args.split}_metrics": results, "eval_command": command},
        )
    return 0


def _cmd_diagnose(args: argparse.Namespace) -> int:
    import torch

    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.speech.speak import CONDITION_NAMES
    from s2g_bench.speech.voices import resolve_voices
    from s2g_bench.student.diagnose import diagnose
    from s2g_bench.student.policy import load_student
    from s2g_bench.train.policy import load_teacher, policy_path

    torch.set_num_threads(args.threads)
    student = load_student(args.policy)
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
    )
    summary = {k: v for k, v in result.items() if k != "grid"}
    print(json.dumps(summary, indent=1))
    return 0


def add_subcommands(sub: argparse._SubParsersAction) -> None:
    """Adds ``train-student``, ``eval-student`` and ``diagnose`` to the parser."""
    from s2g_bench.paths import cache_dir, default_dataset_dir

    default_data = str(default_dataset_dir())
    p = sub.add_parser("train-student", help="train the Speech2Grasp student from the teacher")
    p.add_argument("--data", default=default_data, help="dataset folder (from generate)")
    p.add_argument("--out", default=str(cache_dir() / "runs" / "speech2grasp"), help="run folder")
    p.add_argument("--teacher", default="teacher", help="teacher policy name or folder")
    p.add_argument("--speech-samples", type=int, default=4000, help="first N train samples")
    p.add_argument("--epochs", type=int, default=6)
    p.add_argument("--batch-size", type=int, default=32)
    p.add_argument("--lr", type=float, default=1e-3, help="projector's peak learning rate")
    p.add_argument("--stage-lr-scale", type=float, default=0.1, help="first stages' lr share")
    p.add_argument("--kd-weight", type=float, default=10.0, help="lambda_KD before the off-ramp")
    p.add_argument("--kd-hold", type=float, default=0.5, help="share of steps before the ramp")
    p.add_argument(
        "--query-kd-weight",
        type=float,
        default=0.3,
        help="weight of the KD on the fusion's image-free [CLS] query (0: off, the paper's KD)",
    )
    p.add_argument(
        "--kd-center",
        action="store_true",
        help="L_KD's cosine on [CLS] minus the train samples' mean teacher [CLS]",
    )
    p.add_argument(
        "--map-kd-weight",
        type=float,
        default=0.0,
        help="weight of the maps' pull to the student decoder's maps from the teacher's [CLS]",
    )
    p.add_argument("--teacher-mode", default="cached", choices=["online", "cached"])
    p.add_argument("--speed-perturb", type=float, default=0.1, help="clip speed in 1 +- s")
    p.add_argument(
        "--vocabulary-share", type=float, default=1.0, help="KD-only commands per speech sample"
    )
    p.add_argument(
        "--vocabulary",
        default="categories",
        choices=["all", "others", "categories"],
        help="names they may say",
    )
    p.add_argument("--no-dwt", action="store_true", help="the no-DWT ablation (RGB input)")
    p.add_argument(
        "--shrink-threshold", type=float, default=3.0, help="DWT soft threshold / HH sigma (0: off)"
    )
    p.add_argument("--shrink-ll-levels", type=int, default=2, help="Haar levels denoising LL")
    p.add_argument("--k-utter", type=int, default=8, help="[UTTER] tokens after [SUMMARY]")
    p.add_argument(
        "--projector-mixing",
        type=int,
        default=2,
        help="self-attention blocks before the MLP (0: the paper's per-token MLP)",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--export", default=None, help="write the trained part and card here")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_train)

    p = sub.add_parser("eval-student", help="S / U / H and [CLS] cosine of a student")
    p.add_argument("--policy", default="speech2grasp")
    p.add_argument("--data", default=default_data)
    p.add_argument("--split", default="test", choices=["train", "val", "test"])
    p.add_argument("--limit", type=int, default=None, help="first N samples")
    p.add_argument("--voice", default=None, help="voice of the commands (default: joe)")
    p.add_argument("--condition", default=None, help="acoustic condition (default: clean)")
    p.add_argument("--camera-noise", nargs="+", default=["none"], help="none, mild, severe")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument(
        "--no-shrink", action="store_true", help="plain LL, LH, HL: no wavelet shrinkage"
    )
    p.add_argument("--update-card", action="store_true", help="store the figures in card.json")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_eval)

    p = sub.add_parser("diagnose", help="student vs teacher [CLS]: cosine, KDE and t-SNE plots")
    p.add_argument("--policy", default="speech2grasp")
    p.add_argument("--data", default=default_data)
    p.add_argument("--split", default="test", choices=["train", "val", "test"])
    p.add_argument("--limit", type=int, default=None, help="first N samples")
    p.add_argument("--voices", nargs="+", default=["all"], help="voice set or names; none")
    p.add_argument("--conditions", nargs="+", default=["all"], help="conditions, all or none")
    p.add_argument("--grid-limit", type=int, default=100, help="samples a voice x condition cell")
    p.add_argument("--out", default=str(cache_dir() / "diagnose"), help="folder for JSON and PNGs")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_diagnose)
