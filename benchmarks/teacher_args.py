"""The command line and data split that the teacher benchmark scripts share."""

from __future__ import annotations

import argparse

import numpy as np

from s2g_bench.data.dataset import GraspDataset
from s2g_bench.grasp.metrics import grasp_success, seen_unseen
from s2g_bench.paths import default_dataset_dir


def teacher_parser(doc: str, several: bool = True) -> argparse.ArgumentParser:
    """A parser described by ``doc``'s first line, with ``--policy`` (one teacher, or with
    ``several`` a list), ``--data``, ``--split`` and ``--threads``."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument(
        "--policy",
        nargs="+" if several else None,
        default=["teacher"] if several else "teacher",
        help="teacher names or folders, or training checkpoints' JSON",
    )
    ap.add_argument("--data", default=None, help="dataset folder (default: the full dataset)")
    ap.add_argument("--split", default="test", choices=["train", "val", "test"])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument(
        "--completed-labels",
        action="store_true",
        help="score against the rectangles completed between a part's proposals",
    )
    return ap


def split_for(model, args: argparse.Namespace) -> GraspDataset:
    """The ``--split`` of ``--data`` as ``model`` reads it (its crop and map scale)."""
    cfg = model.cfg
    data = args.data or default_dataset_dir()
    return GraspDataset(
        data,
        args.split,
        cfg.crop,
        cfg.map_scale,
        completed_labels=args.completed_labels,
    )


def top1_metrics(ds: GraspDataset, rects: np.ndarray) -> dict:
    """S, U and H (and the counts) of top-1 rectangles (N, 5), one per sample of ``ds``."""
    ok = [grasp_success(rects[i], ds.target_rects(i)) for i in range(len(ds))]
    return seen_unseen(ok, [s["category_split"] for s in ds.samples])
