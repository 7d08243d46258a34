"""``s2g-bench train-teacher`` and ``s2g-bench eval-teacher``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from s2g_bench.errors import ConfigError


def _cmd_train(args: argparse.Namespace) -> int:

    from s2g_bench.data.dataset import load_data_config
    from s2g_bench.models.teacher import Teacher, TeacherConfig
    from s2g_bench.train.checkpoint import load_checkpoint
    from s2g_bench.train.policy import export_teacher
    from s2g_bench.train.teacher import TrainConfig, train_teacher

    # Without language there is nothing to inject after the decoder stages.
    model_cfg = TeacherConfig(
        use_language=not args.no_language,
        decoder_film=not args.no_language,
        mask_head=args.mask_head,
        depth=args.depth or args.two_stream,
        two_stream=args.two_stream or args.fusion_per_path,
        fusion_per_path=args.fusion_per_path,
        sentence_query=args.sentence_query,
        mask_similarity=args.mask_similarity,
        decode_at_half=args.decode_at_half,
        fusion_ensemble=args.fusion_ensemble,
        fusion_layers=args.fusion_layers,
        **({"widths": tuple(args.widths)} if args.widths else {}),
    )
    cfg = TrainConfig(
        data=str(args.data),
        out=str(args.out),
        model=model_cfg,
        epochs=args.epochs,
        batch_size=args.batch_size,
        lr=args.lr,
        seed=args.seed,
        threads=args.threads,
        train_limit=args.train_limit,
        hflip=args.hflip,
        vflip=args.vflip,
        affine_degrees=args.affine[0] if args.affine else 0.0,
        affine_zoom=args.affine[1] if args.affine else 1.0,
        group_commands=args.group_commands,
        unnamed_categories=args.unnamed_categories,
        mask_weight=args.mask_weight,
        text_noise=args.text_noise,
        distill_from=tuple(args.distill_from),
        distill_weight=args.distill_weight,
        distill_novel=args.distill_novel,
        swa_start=args.swa_start,
        swa_every=args.swa_every,
        reseed_from=args.reseed[0] if args.reseed else None,
        reseed=args.reseed[1] if args.reseed else 1,
        completed_labels=args.completed_labels,
        init_from=args.init_from,
        text_weight_decay=args.text_weight_decay,
    )
    last = train_teacher(cfg, progress=not args.quiet, branch_from=args.branch_from)
    if args.export:
        model = Teacher(model_cfg)
        record = load_checkpoint(last, model)
        what = (
            "The no-language ablation: the teacher's network and training, fed the empty "
            "text, so its grasps cannot depend on the words."
            if args.no_language
            else "The text-conditioned grasp detector (LGD's role in Speech2Grasp), trained from "
            "scratch on the simulator's dataset."
        )
        card = {
            "name": Path(args.export).name,
            "description": what,
            "data": load_data_config(args.data).to_json(),
            "train": cfg.to_json(),
            "history": record["history"],
            "command": " ".join(["s2g-bench", *sys.argv[1:]]),
        }
        for key in ("branched_from", "initialised_from"):
            if key in record:
                card[key] = record[key]
        export_teacher(model, Path(args.export), card)
        print(f"exported {args.export}")
    return 0


def _cmd_eval(args: argparse.Namespace) -> int:
    import torch

    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.train.evaluate import evaluate_model
    from s2g_bench.train.policy import load_teacher

    if args.update_card and args.completed_labels:
        raise ConfigError("--update-card stores the metric's figures: drop --completed-labels")
    torch.set_num_threads(args.threads)
    model = load_teacher(args.policy)
    cfg = model.cfg
    ds = GraspDataset(
        args.data,
        args.split,
        cfg.crop,
        cfg.map_scale,
        depth=cfg.depth,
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
    p = sub.add_parser("train-teacher", help="train the text-conditioned grasp detector")
    p.add_argument("--data", default=default_data, help="dataset folder (from generate)")
    p.add_argument("--out", default=str(cache_dir() / "runs" / "teacher"), help="run folder")
    p.add_argument("--epochs", type=int, default=6)
    p.add_argument("--batch-size", type=int, default=32)
    p.add_argument("--lr", type=float, default=2e-3)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--train-limit", type=int, default=None, help="use the first N train samples")
    p.add_argument("--no-language", action="store_true", help="the no-language ablation")
    p.add_argument("--hflip", action="store_true", help="mirror half the training scenes")
    p.add_argument("--vflip", action="store_true", help="also mirror half the scenes top to bottom")
    p.add_argument(
        "--group-commands",
        type=float,
        default=0.0,
        metavar="SHARE",
        help="ask this share of samples for their target by its super-category (where unique)",
    )
    p.add_argument(
        "--unnamed-categories",
        type=int,
        default=0,
        metavar="K",
        help="never name K seen categories in training (a word naming nothing instead)",
    )
    p.add_argument(
        "--affine",
        nargs=2,
        type=float,
        metavar=("DEGREES", "ZOOM"),
        help="turn (within DEGREES either way) and zoom (1/ZOOM to ZOOM) half the training scenes",
    )
    p.add_argument(
        "--mask-head",
        action="store_true",
        help="also predict the named object's mask (auxiliary loss) and gate the quality map",
    )
    p.add_argument(
        "--depth", action="store_true", help="also read the camera's depth (RGB-D input)"
    )
    p.add_argument(
        "--two-stream",
        action="store_true",
        help="an RGB path beside the RGB-D one, one shared [CLS], maps averaged (implies --depth)",
    )
    p.add_argument(
        "--fusion-per-path",
        action="store_true",
        help="two image paths, RGB and RGB (RGB-D and RGB with --depth), each its own fusion, "
        "the [CLS] theirs side by side, maps averaged",
    )
    p.add_argument(
        "--sentence-query",
        action="store_true",
        help="start the fusion's [CLS] query from MiniLM's mean-pooled sentence embedding",
    )
    p.add_argument(
        "--fusion-ensemble",
        type=int,
        default=1,
        metavar="K",
        help="K fusions from their own initial weights, the one [CLS] the mean of theirs",
    )
    p.add_argument(
        "--fusion-layers",
        type=int,
        default=1,
        metavar="N",
        help="layers of the fusion (ALBEF's has 6; the shipped teacher's 1)",
    )
    p.add_argument(
        "--widths",
        type=int,
        nargs=4,
        default=None,
        metavar="C",
        help="channels of the U-net's four encoder stages, the decoder mirroring them (default: "
        "TeacherConfig's, the shipped teacher's)",
    )
    p.add_argument(
        "--mask-similarity",
        action="store_true",
        help="with --mask-head: the mask's logits are the cosine of text-free pixel embeddings "
        "and the [CLS] (LSeg-style) instead of a head channel",
    )
    p.add_argument(
        "--decode-at-half",
        action="store_true",
        help="the decoder's last stage and the grasp head at the maps' resolution (half the "
        "crop's) instead of a quarter upsampled",
    )
    p.add_argument("--mask-weight", type=float, default=1.0, help="weight of the mask loss")
    p.add_argument(
        "--text-weight-decay",
        type=float,
        default=None,
        metavar="WD",
        help="AdamW weight decay of the fusions' and FiLMs' weight matrices alone (default: "
        "the same 1e-4 as every other parameter)",
    )
    p.add_argument(
        "--text-noise",
        type=float,
        default=0.0,
        help="Gaussian noise on the frozen MiniLM token features in training, its std this share "
        "of the train split's word tokens' own spread in every direction (0: none)",
    )
    p.add_argument(
        "--distill-from",
        nargs="+",
        default=[],
        metavar="TEACHER",
        help="also match the mean maps of these trained teachers (policy names or checkpoint "
        "JSONs) on the train split",
    )
    p.add_argument(
        "--distill-weight", type=float, default=1.0, help="weight of that distillation loss"
    )
    p.add_argument(
        "--distill-novel",
        type=float,
        default=0.0,
        metavar="SHARE",
        help="share of training samples asked about a word naming no category instead, "
        "trained toward the --distill-from teachers' maps for it",
    )
    p.add_argument(
        "--swa-start",
        type=int,
        default=None,
        metavar="EPOCH",
        help="stochastic weight averaging from this epoch: the learning rate held there, the "
        "weights averaged, the run ending with their mean (BatchNorm recomputed)",
    )
    p.add_argument(
        "--swa-every", type=int, default=50, metavar="STEPS", help="steps between SWA snapshots"
    )
    p.add_argument(
        "--reseed",
        type=int,
        nargs=2,
        default=None,
        metavar=("EPOCH", "SEED"),
        help="from this epoch on, draw the batch order and augmentations from SEED (a branch "
        "of the run with --branch-from, for a model soup)",
    )
    p.add_argument(
        "--branch-from",
        default=None,
        metavar="CKPT",
        help="start from this checkpoint JSON of a run with the same config but for the SWA "
        "and --reseed flags, taken before they act (its epochs are this run's, step for step)",
    )
    p.add_argument(
        "--completed-labels",
        action="store_true",
        help="train on the rectangles completed between a part's proposals",
    )
    p.add_argument(
        "--init-from",
        default=None,
        metavar="TEACHER",
        help="start from this trained teacher's weights (policy name or checkpoint JSON; the "
        "same network but for language, such as teacher-nolang) instead of the seed's",
    )
    p.add_argument("--export", default=None, help="write the final weights and card here")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_train)

    p = sub.add_parser("eval-teacher", help="S / U / H of a teacher on a dataset split")
    p.add_argument("--policy", default="teacher", help="policy name under policies/ or a folder")
    p.add_argument("--data", default=default_data)
    p.add_argument("--split", default="test", choices=["train", "val", "test"])
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default=None, help="write per-sample results (JSON) here")
    p.add_argument(
        "--camera-noise",
        nargs="*",
        default=[],
        choices=["mild", "severe"],
        help="also score under these seeded camera-noise levels",
    )
    p.add_argument(
        "--completed-labels",
        action="store_true",
        help="score against the rectangles completed between a part's proposals",
    )
    p.add_argument("--update-card", action="store_true", help="store the figures in card.json")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_eval)
