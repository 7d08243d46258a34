"""Training the teacher: the map MSE over scene-grouped batches, a checkpoint every epoch.

``train_teacher(cfg)`` resumes from the newest checkpoint in ``cfg.out`` when there is one
(same config required), so a killed run continues where its last finished epoch left it. The
order of batches in epoch ``e`` depends only on ``(seed, e)``, and torch's RNG state is in the
checkpoint, so a resumed run repeats an uninterrupted one's batches. The shipped teachers'
configs are data: ``recipes/teacher.toml`` and ``recipes/teacher-nolang.toml``.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from s2g_bench.configs import config_from_dict
from s2g_bench.data.augment import mirror_batch, mirror_masks
from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.errors import ConfigError
from s2g_bench.models.teacher import Teacher, TeacherConfig
from s2g_bench.train.checkpoint import (
    latest_checkpoint,
    load_checkpoint,
    machine_record,
    save_checkpoint,
)


@dataclass(frozen=True)
class TrainConfig:
    """How the teacher is trained.

    Attributes:
        data: Dataset folder (from ``s2g-bench generate``).
        out: Run folder for checkpoints and the log.
        model: Architecture (``use_language=False`` for the ablation).
        epochs: Passes over the train split.
        batch_size: Samples a batch (whole scenes; a batch may hold a few fewer).
        lr: Peak AdamW learning rate (linear warm-up over 200 steps, cosine decay).
        weight_decay: AdamW weight decay.
        seed: Initialisation and batch-order seed.
        threads: torch CPU threads.
        train_limit: Use only the first N train samples (None: all).
        val_limit: Samples of the val split scored after each epoch.
        hflip: Mirror each training scene left to right with probability 1/2
            (:func:`~s2g_bench.data.augment.mirror_batch`), drawn from ``(seed, epoch)``.
        mask_weight: Weight of the target-mask loss (:func:`mask_loss`; models with
            ``mask_head`` only).
    """

    data: str
    out: str
    model: TeacherConfig = field(default_factory=TeacherConfig)
    epochs: int = 20
    batch_size: int = 32
    lr: float = 2e-3
    weight_decay: float = 1e-4
    seed: int = 0
    threads: int = 2
    train_limit: int | None = None
    val_limit: int = 300
    hflip: bool = True
    mask_weight: float = 1.0

    def __post_init__(self) -> None:
        for name in ("epochs", "batch_size", "threads", "val_limit"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ConfigError(f"{name} must be a whole number >= 1, got {value!r}")
        if self.train_limit is not None and (
            isinstance(self.train_limit, bool)
            or not isinstance(self.train_limit, int)
            or self.train_limit < 1
        ):
            raise ConfigError(f"train_limit must be None or >= 1, got {self.train_limit!r}")
        for name in ("lr", "weight_decay", "mask_weight"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise ConfigError(f"{name} must be a finite number >= 0, got {value!r}")
        if self.lr == 0:
            raise ConfigError("lr must be > 0, got 0")

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["model"] = self.model.to_json()
        return d

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> TrainConfig:
        """The config of a checkpoint, card or recipe (``model`` as :meth:`TeacherConfig.to_json`).

        Raises:
            ConfigError: a field this trainer does not have.
        """
        model = TeacherConfig.from_json(d.get("model", {}))
        return config_from_dict(cls, {**d, "model": model}, "teacher training config")


POSITIVE_WEIGHT = 10.0  # weight of the quality map's positive pixels


def map_loss(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """The grasp loss: squared errors of the four maps (B, 4, h, w).

    Quality: MSE over every pixel, positives weighted ``POSITIVE_WEIGHT`` (they cover ~0.3% of
    a map here: the objects are small in the image). cos, sin and width: MSE over the positive
    pixels only, where they are defined (elsewhere their target 0 means nothing, and plain MSE
    there drove the predicted widths to 0).
    """
    pos = (target[:, 0] > 0).float()  # (B, h, w)
    weight = 1.0 + (POSITIVE_WEIGHT - 1.0) * pos
    quality = ((pred[:, 0] - target[:, 0]).pow(2) * weight).mean()
    rest = ((pred[:, 1:] - target[:, 1:]).pow(2).sum(1) * pos).sum() / pos.sum().clamp(min=1.0)
    return quality + rest


def mask_loss(logits: torch.Tensor, object_mask: torch.Tensor, maps: torch.Tensor) -> torch.Tensor:
    """Binary cross-entropy of the target-mask logits (B, h, w) against the target object's
    pixels, widened by the quality map's positives (B, 4, h, w) so the gate never closes on a
    grasp that overhangs a thin part's outline."""
    target = (object_mask | (maps[:, 0] > 0)).float()
    return torch.nn.functional.binary_cross_entropy_with_logits(logits, target)


def teacher_loss(
    out: dict[str, Any], maps: torch.Tensor, masks: torch.Tensor, mask_weight: float
) -> torch.Tensor:
    """The teacher's loss from its forward ``out``: :func:`map_loss`, plus ``mask_weight``
    times :func:`mask_loss` with a mask head.

    Args:
        out: :meth:`Teacher.forward`'s output.
        maps: (B, 4, h, w) target maps; ``masks``: (B, h, w) bool, the target's pixels.
    """
    loss = map_loss(out["maps"], maps)
    if "mask" in out:
        loss = loss + mask_weight * mask_loss(out["mask"], masks, maps)
    return loss


def lr_at(step: int, total: int, peak: float) -> float:
    """Linear warm-up over ``min(200, total / 10)`` steps, then cosine decay to 0 at ``total``."""
    warm = min(200, max(1, total // 10))
    if step < warm:
        return peak * (step + 1) / warm
    return 0.5 * peak * (1 + math.cos(math.pi * (step - warm) / max(1, total - warm)))


def _same_run(stored: dict[str, Any], cfg: TrainConfig) -> bool:
    """Whether a stored run's ``train_config`` is ``cfg`` (the run folder may have moved)."""
    now = json.loads(json.dumps(cfg.to_json()))  # as stored: tuples become lists
    return {**stored, "out": cfg.out} == now


def _resume(
    out: Path, cfg: TrainConfig, model: Teacher, optimizer: torch.optim.Optimizer
) -> tuple[int, list[dict[str, Any]]]:
    """The next epoch and the history so far of the run in ``out`` (0 and [] for a new run),
    its weights and optimizer state loaded.

    Raises:
        ConfigError: ``out`` holds a run with another config.
    """
    last = latest_checkpoint(out)
    if last is None:
        return 0, []
    # Configs first, so another architecture is named as such, not as unfitting weights.
    try:
        stored = json.loads(last.read_text())["train_config"]
    except (OSError, json.JSONDecodeError, KeyError):
        stored = None  # load_checkpoint names the problem
    if stored is not None and not _same_run(stored, cfg):
        raise ConfigError(f"{out} holds a run with another config; pick a new --out")
    record = load_checkpoint(last, model, optimizer)
    return record["epoch"] + 1, record["history"]


def train_teacher(cfg: TrainConfig, progress: bool = True, device: str = "cpu") -> Path:
    """Trains (or resumes) a teacher; returns the newest checkpoint's JSON path.

    Args:
        cfg: The run.
        progress: Show a progress bar.
        device: Where to train (:func:`~s2g_bench.device.resolve_device`); the network is
            seeded and initialised on the CPU first, so a CPU run is unchanged by it. Not part
            of the config: a run may resume on another device.
    """
    from tqdm import tqdm

    from s2g_bench.device import resolve_device
    from s2g_bench.train.evaluate import evaluate_model

    torch.set_num_threads(cfg.threads)
    dev = resolve_device(device)
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    torch.manual_seed(cfg.seed)
    model = Teacher(cfg.model).to(dev)  # a no-op on the CPU
    optimizer = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    start, history = _resume(out, cfg, model, optimizer)
    m = cfg.model
    train, val = (
        GraspDataset(cfg.data, split, m.crop, m.map_scale, limit)
        for split, limit in (("train", cfg.train_limit), ("val", cfg.val_limit))
    )
    model.text_tokens(sorted({s["instruction"] for s in train.samples + val.samples}))  # warm cache
    steps_per_epoch = len(make_loader(train, cfg.batch_size, 0))  # its batch_sampler's length
    total = steps_per_epoch * cfg.epochs
    last = latest_checkpoint(out)
    for epoch in range(start, cfg.epochs):
        model.train()
        loader = make_loader(train, cfg.batch_size, seed=cfg.seed * 1000 + epoch)
        flips = np.random.default_rng([cfg.seed, epoch])
        t0, losses = time.time(), []
        bar = tqdm(loader, desc=f"epoch {epoch + 1}/{cfg.epochs}", disable=not progress)
        for k, batch in enumerate(bar):
            for group in optimizer.param_groups:
                group["lr"] = lr_at(epoch * steps_per_epoch + k, total, cfg.lr)
            images, maps, masks = batch["images"], batch["maps"], batch["target_masks"]
            if cfg.hflip:
                flip = flips.random(len(images)) < 0.5
                images, maps = mirror_batch(images, maps, batch["image_index"], flip, train.crop)
                masks = mirror_masks(masks, batch["image_index"], flip)
            maps, masks = maps.to(dev), masks.to(dev)  # the images move in preprocess
            tokens, mask = model.text_tokens(batch["instructions"])
            pred = model(images, tokens, mask, image_index=batch["image_index"])
            loss = teacher_loss(pred, maps, masks, cfg.mask_weight)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            losses.append(float(loss.detach()))
            bar.set_postfix(loss=f"{np.mean(losses[-50:]):.4f}")
        entry: dict[str, Any] = {"epoch": epoch, "train_loss": float(np.mean(losses))}
        entry["val"] = evaluate_model(model, val, progress=False)["aggregated"]
        entry["seconds"] = round(time.time() - t0, 1)
        entry["machine"] = machine_record()
        if dev.type != "cpu":  # CPU records stay as they were
            entry["device"] = str(dev)
        history.append(entry)
        print(json.dumps(history[-1]), flush=True)
        state = {"train_config": cfg.to_json(), "history": history}
        last = save_checkpoint(out, epoch, model, optimizer, state)
    if last is None:
        raise ConfigError(f"{out}: no epoch was trained")  # unreachable with epochs >= 1
    return last
