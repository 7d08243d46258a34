"""An unknown name sent to what looks unlike every seen category (novelty detection for GZSL).

    python benchmarks/novelty_gate.py --policy teacher --split test

Socher et al. (2013) answer generalised zero-shot recognition in two steps: an outlier detector
decides whether an image looks like any seen class, and only images that do not are given to the
zero-shot model. Here the detector works on the teacher's own encoder cells, which no text
reaches: each cell of the crop's 1/8 grid has the unit-norm concatenation of the unit-norm 1/8
features and of the bilinearly upsampled, unit-norm 1/16 (bottleneck) features. Every seen
category gets a prototype, the normalised mean of the cells its objects cover in the train
split's scenes (a cell belongs to an object when the object's pixels cover at least half of it),
and the table one of the cells that no object touches. A cell's novelty is one minus its largest
cosine with those 39 prototypes; ``--quantile`` (0.95) of the novelty of the val split's object
cells (only seen categories there) is the threshold above which a cell is novel, so 5% of seen
objects' cells are, by construction.

A command whose object phrase is outside the training vocabulary (the rule of
``novel_names.py``) then takes the teacher's best grasp among the novel cells' map pixels
(``strict``), or only when some novel pixel's smoothed quality is at least ``--support`` (0.5)
of the map's best (``fallback``); commands in the vocabulary keep the teacher's grasp, so seen
samples do not change. Prints S, U and H of the teacher and of both rules, and how novel the test
scenes' objects are (the share of novel cells on targets of unseen commands, on other objects
of unseen and of seen categories).
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import torch
import torch.nn.functional as F
from novel_names import SeenNames, parse
from teacher_args import split_for, teacher_parser, top1_metrics

from s2g_bench.data.dataset import GraspDataset
from s2g_bench.grasp.maps import maps_to_rects, smooth_maps
from s2g_bench.sim.objects.library import categories, category_info
from s2g_bench.train.policy import load_teacher

CELL = 8  # crop pixels per side of a 1/8 encoder cell
TABLE = -1  # a cell no object touches
MIXED = -2  # a cell no object covers half of, but some object touches


@torch.no_grad()
def cell_features(model, images: torch.Tensor) -> torch.Tensor:
    """(S, C, h/8, w/8) unit-norm cell features of a batch of scene images (no text)."""
    feats = model.encode_image(images)
    fine, coarse = F.normalize(feats[2], dim=1), F.normalize(feats[3], dim=1)
    coarse = F.interpolate(coarse, size=fine.shape[-2:], mode="bilinear", align_corners=False)
    return F.normalize(torch.cat([fine, coarse], dim=1), dim=1)


def cell_labels(ds: GraspDataset, scene: int) -> np.ndarray:
    """(h/8, w/8) int: per cell the object index covering at least half of it, ``TABLE`` where
    no object's pixel falls, else ``MIXED``."""
    top, left, h, w = ds.crop
    seg = ds.masks[scene, top : top + h, left : left + w].astype(np.int16)
    blocks = seg.reshape(h // CELL, CELL, w // CELL, CELL).transpose(0, 2, 1, 3)
    blocks = blocks.reshape(h // CELL, w // CELL, CELL * CELL)
    labels = np.full(blocks.shape[:2], MIXED, np.int16)
    labels[(blocks < 0).all(-1)] = TABLE
    for k in range(len(ds.scene_objects[scene])):
        labels[(blocks == k).mean(-1) >= 0.5] = k
    return labels


def scene_loader(ds: GraspDataset, batch: int = 32):
    """(scene indices, images) in batches over the split's scenes."""
    scenes = sorted({s["scene"] for s in ds.samples})
    for i in range(0, len(scenes), batch):
        chunk = scenes[i : i + batch]
        yield chunk, torch.stack([ds.image(s) for s in chunk])


@torch.no_grad()
def prototypes(model, ds: GraspDataset) -> torch.Tensor:
    """(K + 1, C) unit-norm prototypes of the seen categories in ``ds``'s scenes, in
    ``categories("seen")`` order, and of the table, last."""
    names = list(categories("seen"))
    index = {c: k for k, c in enumerate(names)}
    sums = None
    for chunk, images in scene_loader(ds):
        feats = cell_features(model, images).permute(0, 2, 3, 1)  # (S, h, w, C)
        if sums is None:
            sums = torch.zeros(len(names) + 1, feats.shape[-1], dtype=torch.float64)
        for f, scene in zip(feats, chunk, strict=True):
            labels = cell_labels(ds, scene)
            objects = ds.scene_objects[scene]
            for k, cat in enumerate(objects):
                on = torch.from_numpy(labels == k)
                if on.any():
                    sums[index[cat]] += f[on].sum(0).double()
            sums[-1] += f[torch.from_numpy(labels == TABLE)].sum(0).double()
    return F.normalize(sums.float(), dim=1)


def novelty(feats: torch.Tensor, protos: torch.Tensor) -> torch.Tensor:
    """(S, h, w) one minus each cell's largest cosine with the prototypes."""
    return 1.0 - torch.einsum("schw,kc->skhw", feats, protos).amax(1)


@torch.no_grad()
def threshold(model, ds: GraspDataset, protos: torch.Tensor, quantile: float) -> float:
    """The ``quantile`` of the novelty of ``ds``'s object cells."""
    values = []
    for chunk, images in scene_loader(ds):
        nov = novelty(cell_features(model, images), protos).numpy()
        for n, scene in zip(nov, chunk, strict=True):
            values.append(n[cell_labels(ds, scene) >= 0])
    return float(np.quantile(np.concatenate(values), quantile))


@torch.no_grad()
def score(model, ds: GraspDataset, protos: torch.Tensor, tau: float, support: float) -> dict:
    """S, U and H of the teacher and of the two rules on ``ds``, and the test scenes' novelty."""
    vocabulary = SeenNames().vocabulary
    cfg = model.cfg
    top, left = cfg.crop[0], cfg.crop[1]
    rects = {k: np.zeros((len(ds), 5), np.float32) for k in ("teacher", "strict", "fallback")}
    by_scene: dict[int, list[int]] = {}
    for i, s in enumerate(ds.samples):
        by_scene.setdefault(s["scene"], []).append(i)
    gated = {"strict": 0, "fallback": 0, "unknown_commands": 0}
    novel_share = {"target_unseen_commands": [], "other_unseen": [], "other_seen": []}
    for chunk, images in scene_loader(ds, 16):
        novel_cells = (novelty(cell_features(model, images), protos) > tau).numpy()
        for scene, image, novel in zip(chunk, images, novel_cells, strict=True):
            samples = by_scene[scene]
            texts = [ds.samples[i]["instruction"] for i in samples]
            tokens, mask = model.text_tokens(texts)
            maps = model(image[None].expand(len(texts), -1, -1, -1), tokens, mask)["maps"].numpy()
            scale = maps.shape[-1] // novel.shape[-1]
            novel_px = np.kron(novel, np.ones((scale, scale), bool))
            labels = cell_labels(ds, scene)
            for i, m in zip(samples, maps, strict=True):
                s = ds.samples[i]
                own = maps_to_rects(m, cfg.map_scale, cfg.height_ratio)[0]
                rects["teacher"][i] = own
                rects["strict"][i] = rects["fallback"][i] = own
                parsed = parse(s["instruction"])
                if parsed is None or parsed[1] in vocabulary:
                    continue
                gated["unknown_commands"] += 1
                for k, cat in enumerate(ds.scene_objects[scene]):
                    if not (labels == k).any():
                        continue
                    key = (
                        "target_unseen_commands"
                        if k == s["object"]
                        else f"other_{category_info(cat).split}"
                    )
                    novel_share[key].append(float(novel[labels == k].mean()))
                if not novel_px.any():
                    continue
                inside = maps_to_rects(m, cfg.map_scale, cfg.height_ratio, within=novel_px)[0]
                rects["strict"][i] = inside
                gated["strict"] += 1
                q = smooth_maps(m)[0]
                if q[novel_px].max() >= support * q.max():
                    rects["fallback"][i] = inside
                    gated["fallback"] += 1
    for r in rects.values():  # crop pixels to image pixels
        r[:, 0] += left
        r[:, 1] += top
    result: dict = {"threshold": tau, "gated": gated}
    result["novel_cell_share"] = {k: float(np.mean(v)) for k, v in novel_share.items() if v}
    result.update({key: top1_metrics(ds, r) for key, r in rects.items()})
    return result


def main() -> None:
    ap = teacher_parser(__doc__, several=False)
    ap.add_argument("--quantile", type=float, default=0.95, help="of val object cells' novelty")
    ap.add_argument("--support", type=float, default=0.5, help="fallback: share of the best q")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    model = load_teacher(args.policy)
    model.eval()
    train = split_for(model, argparse.Namespace(**{**vars(args), "split": "train"}))
    val = split_for(model, argparse.Namespace(**{**vars(args), "split": "val"}))
    protos = prototypes(model, train)
    tau = threshold(model, val, protos, args.quantile)
    ds = split_for(model, args)
    result = {"policy": args.policy, "split": args.split}
    result.update({"quantile": args.quantile, "support": args.support})
    result.update(score(model, ds, protos, tau, args.support))
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
