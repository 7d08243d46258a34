"""``s2g-bench train-teacher`` and ``s2g-bench eval-teacher``, and the recipe flags that
``train-student`` shares."""

from __future__ import annotations

import argparse
import json
import shlex
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from s2g_bench.argtypes import (
    ensure_output_dir,
    int_range,
    output_dir,
    output_file,
    positive_float,
    positive_int,
    seed_int,
)
from s2g_bench.device import add_device_argument
from s2g_bench.errors import ConfigError

if TYPE_CHECKING:
    from s2g_bench.train.recipe import Recipe

THREADS = int_range(1, 256)
# Flags that override one field of a recipe's config: (flag, field, type, help).
_FIELD_FLAGS: tuple[tuple[str, str, Callable[[str], Any], str], ...] = (
    ("--epochs", "epochs", positive_int, "passes over the training samples"),
    ("--batch-size", "batch_size", positive_int, "samples a batch"),
    ("--lr", "lr", positive_float, "peak learning rate"),
    ("--seed", "seed", seed_int, "initialisation, batch-order and augmentation seed"),
    ("--threads", "threads", THREADS, "torch CPU threads"),
)


def add_recipe_arguments(p: argparse.ArgumentParser, default_recipe: str, default_out: str) -> None:
    """The flags of a training command: the recipe, the machine's folders, overrides."""
    from s2g_bench.paths import default_dataset_dir

    p.add_argument(
        "--recipe",
        default=default_recipe,
        help=f"a recipe under recipes/ or a .toml path (default: {default_recipe}, the shipped one)",
    )
    p.add_argument("--data", default=str(default_dataset_dir()), help="dataset folder (generate)")
    p.add_argument(
        "--out",
        type=output_dir,
        default=default_out,
        help="run folder (checkpoints; resumed if there)",
    )
    for flag, _, kind, what in _FIELD_FLAGS:
        p.add_argument(flag, type=kind, default=None, help=f"{what} (default: the recipe's)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override any field of the recipe's config, dotted keys and TOML values "
        "(--set model.widths=[20,40,80,160] --set hflip=false); repeatable",
    )
    p.add_argument(
        "--export", type=output_dir, default=None, help="write the final weights and card here"
    )
    add_device_argument(p)
    p.add_argument("--quiet", action="store_true")


def recipe_from_args(args: argparse.Namespace, kind: str, extra: tuple[str, ...] = ()) -> Recipe:
    """The recipe named by ``args`` with every override applied: ``--set`` first, then the
    field flags, then ``extra`` (``key=value`` strings from the command's own flags)."""
    from s2g_bench.train.recipe import load_recipe

    flags = tuple(
        f"{name}={getattr(args, name)}"
        for _, name, _, _ in _FIELD_FLAGS
        if getattr(args, name) is not None
    )
    return load_recipe(args.recipe, kind, (*args.set, *flags, *extra))


def run_card(recipe: Recipe, args: argparse.Namespace, config: dict[str, Any]) -> dict[str, Any]:
    """The card fields every exported policy shares: its name, description, data, training
    config, recipe and the command that trained it."""
    from s2g_bench.data.dataset import load_data_config

    return {
        "name": Path(args.export).name,
        "description": recipe.description,
        "data": load_data_config(args.data).to_json(),
        "train": config,
        "recipe": recipe.card_record(),
        "command": shlex.join(["s2g-bench", *(a for a in args.argv if a != "--quiet")]),
    }


def _cmd_train(args: argparse.Namespace) -> int:
    from s2g_bench.models.teacher import Teacher
    from s2g_bench.train.checkpoint import load_checkpoint
    from s2g_bench.train.policy import export_teacher
    from s2g_bench.train.teacher import TrainConfig, train_teacher

    extra = () if args.train_limit is None else (f"train_limit={args.train_limit}",)
    recipe = recipe_from_args(args, "teacher", extra)
    cfg = TrainConfig.from_json({**recipe.config, "data": str(args.data), "out": str(args.out)})
    ensure_output_dir(args.out)  # before training, not after its first epoch
    last = train_teacher(cfg, progress=not args.quiet, device=args.device)
    if args.export:
        model = Teacher(cfg.model)
        record = load_checkpoint(last, model)
        card = {**run_card(recipe, args, cfg.to_json()), "history": record["history"]}
        export_teacher(model, Path(args.export), card)
        print(f"exported {args.export}")
    return 0


def _cmd_eval(args: argparse.Namespace) -> int:
    import torch

    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.device import resolve_device
    from s2g_bench.train.evaluate import evaluate_model
    from s2g_bench.train.policy import load_teacher

    if args.update_card and args.completed_labels:
        raise ConfigError("--update-card stores the metric's figures: drop --completed-labels")
    torch.set_num_threads(args.threads)
    model = load_teacher(args.policy).to(resolve_device(args.device))
    cfg = model.cfg
    ds = GraspDataset(
        args.data,
        args.split,
        cfg.crop,
        cfg.map_scale,
        completed_labels=args.completed_labels,
    )
    result = evaluate_model(model, ds, progress=not args.quiet)
    print(json.dumps(result["aggregated"]))
    noisy = {}
    for noise in args.camera_noise:
        noisy[noise] = evaluate_model(model, ds, camera_noise=noise)["aggregated"]
        print(json.dumps({"camera_noise": noise, **noisy[noise]}), flush=True)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    if args.update_card:
        from s2g_bench.train.policy import policy_path, update_card

        command = (
            f"s2g-bench eval-teacher --policy {args.policy} --split {args.split} "
            f"--threads {args.threads}"
            + (f" --camera-noise {' '.join(args.camera_noise)}" if args.camera_noise else "")
            + (f" --device {args.device}" if args.device != "cpu" else "")
        )
        fields = {f"{args.split}_metrics": result["aggregated"], "eval_command": command}
        if noisy:
            fields[f"{args.split}_metrics_camera_noise"] = noisy
        update_card(policy_path(args.policy), fields)
    return 0


def add_subcommands(sub: argparse._SubParsersAction) -> None:
    """Adds ``train-teacher`` and ``eval-teacher`` to the ``s2g-bench`` parser."""
    from s2g_bench.paths import cache_dir, default_dataset_dir

    default_data = str(default_dataset_dir())
    p = sub.add_parser(
        "train-teacher",
        help="train the text-conditioned grasp detector from a recipe",
        description="Trains a teacher from a recipe (recipes/*.toml; the default trains the "
        "shipped teacher). Rerun with the same --out to resume.",
    )
    add_recipe_arguments(p, "teacher", str(cache_dir() / "runs" / "teacher"))
    p.add_argument(
        "--train-limit", type=positive_int, default=None, help="use the first N train samples"
    )
    p.set_defaults(func=_cmd_train)

    p = sub.add_parser("eval-teacher", help="S / U / H of a teacher on a dataset split")
    p.add_argument("--policy", default="teacher", help="policy name under policies/ or a folder")
    p.add_argument("--data", default=default_data)
    p.add_argument("--split", default="test", choices=["train", "val", "test"])
    p.add_argument("--threads", type=THREADS, default=2)
    p.add_argument(
        "--out", type=output_file(), default=None, help="write per-sample results (JSON) here"
    )
    p.add_argument(
        "--camera-noise",
        nargs="*",
        default=[],
        choices=["mild", "severe", "mild-255", "severe-255"],
        help="also score under these seeded camera-noise levels",
    )
    p.add_argument(
        "--completed-labels",
        action="store_true",
        help="score against the rectangles completed between a part's proposals",
    )
    p.add_argument("--update-card", action="store_true", help="store the figures in card.json")
    add_device_argument(p)
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_eval)
