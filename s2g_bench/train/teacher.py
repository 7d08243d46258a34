"""Training the teacher: the map MSE over scene-grouped batches, a checkpoint every epoch.

``train_teacher(cfg)`` resumes from the newest checkpoint in ``cfg.out`` when there is one
(same config required), so a killed run continues where its last finished epoch left it. The
order of batches in epoch ``e`` depends only on ``(seed, e)`` (``TrainConfig.epoch_seed``), and
torch's RNG state is in the checkpoint, so a resumed run repeats an uninterrupted one's batches.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from s2g_bench.data.augment import (
    affine_draws,
    affine_grasp_maps,
    affine_images,
    affine_masks,
    mirror_batch,
    mirror_grasp_maps,
    mirror_masks,
)
from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.errors import CheckpointError, ConfigError
from s2g_bench.models.teacher import Teacher, TeacherConfig
from s2g_bench.models.vocabulary import benchmark_words, novel_words
from s2g_bench.train.checkpoint import (
    latest_checkpoint,
    load_checkpoint,
    machine_record,
    read_checkpoint,
    save_checkpoint,
)
from s2g_bench.train.distill import (
    check_members,
    distill_loss,
    ensemble_targets,
    novel_instructions,
)
from s2g_bench.train.group_commands import group_instructions
from s2g_bench.train.unnamed_categories import unnamed_categories, unnamed_instructions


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
        text_weight_decay: AdamW weight decay of the text side's weight matrices alone
            (:func:`text_side_weights`: every fusion's and every FiLM's), the rest keeping
            ``weight_decay``. An undriven weight keeps ``exp(-decay * sum(lr))`` of its
            initial value; over 20 epochs of the default dataset the rates sum to about 7.9, so
            1e-4 keeps it whole and 0.2 a fifth (tried: ``benchmarks/TEACHER-EXPERIMENTS.md``).
            None: ``weight_decay`` for every parameter, one optimizer group.
        seed: Initialisation and batch-order seed (the order's until ``reseed_from``).
        threads: torch CPU threads.
        train_limit: Use only the first N train samples (None: all).
        val_limit: Samples of the val split scored after each epoch.
        hflip: Mirror each training scene left to right with probability 1/2
            (:func:`~s2g_bench.data.augment.mirror_batch`), drawn from ``(seed, epoch)``.
        vflip: Also mirror each training scene top to bottom with probability 1/2, drawn
            independently from ``(seed, epoch, 1)`` (so ``hflip``'s draws are unchanged).
        affine_degrees: With ``affine_zoom``, turn and zoom half the training scenes (drawn
            from ``(seed, epoch, 4)``, after the mirrors) about the crop's centre, as GR-ConvNet
            and GG-CNN train: the turn uniform within this many degrees either way, the zoom
            log-uniform in ``[1 / affine_zoom, affine_zoom]``; images, maps and masks move
            together (:func:`~s2g_bench.data.augment.affine_grasp_maps`). 0 and 1: none.
        affine_zoom: The largest zoom factor (>= 1).
        group_commands: Share of the training samples each epoch (drawn from ``(seed, epoch,
            5)``) asked for their target by its super-category instead of its name ("grasp the
            workshop tool"), where it is the one object of its group in the scene
            (:mod:`s2g_bench.train.group_commands`); same ground truth. 0: never.
        unnamed_categories: This many seen categories (drawn from ``(seed, 6)``) are never
            named in training: their commands name them by a word naming nothing in the
            benchmark, fixed per sample (:mod:`s2g_bench.train.unnamed_categories`, a probe
            of mutual exclusivity); same ground truth. 0: none.
        mask_weight: Weight of the target-mask loss (:func:`mask_loss`; models with
            ``mask_head`` only).
        text_noise: Gaussian noise on every real token of the frozen MiniLM features in
            training (not in evaluation), shaped like the features themselves: its covariance
            is ``text_noise**2`` times that of the train split's word tokens
            (:func:`token_noise_factor`), so it blurs the directions in which names differ,
            and the fusion must answer alike to nearby names rather than to each seen name's
            exact vector. Drawn from ``(seed, epoch, 2)``. 0 adds none, and so does a model
            without language.
        distill_from: Trained teachers (policy names or folders, or checkpoint JSONs) whose
            mean maps on the train split the model also learns to match
            (:mod:`s2g_bench.train.distill`); empty: the ground truth alone.
        distill_weight: Weight of that distillation loss beside the ground truth's.
        distill_novel: Share of the training samples each epoch (drawn from
            ``(seed, epoch, 3)``) asked instead "grasp the WORD" for a fixed word of MiniLM's
            vocabulary naming no category of the benchmark
            (:func:`~s2g_bench.train.distill.novel_instructions`), and trained toward the
            ``distill_from`` teachers' maps for it alone (no ground truth exists for it; the
            distillation loss still weights the quality at the sample's own ground-truth
            positives, as for its own instruction).
        swa_start: Stochastic weight averaging (:mod:`s2g_bench.train.swa`) from this epoch
            on: the learning rate holds at the cosine schedule's value at the epoch's first
            step, the weights are averaged every ``swa_every`` steps, and the final checkpoint
            holds their mean with BatchNorm statistics recomputed over the train split (what
            ``--export`` ships; its last history entry also scores the last iterate). Before
            it the run is the plain one, step for step, so a run can branch from a plain run's
            checkpoint of an earlier epoch (``train_teacher(branch_from=...)``). None: off.
        swa_every: Steps between SWA's weight snapshots.
        reseed_from: From this epoch on, the batch order and every per-epoch draw (mirrors,
            turns, commands, noise) come from ``reseed`` in place of ``seed``. Runs that differ
            only in ``reseed`` share their first ``reseed_from`` epochs step for step and then
            see the scenes in other orders: branches of one trajectory, which a run can start
            from the plain run's checkpoint of an earlier epoch (``branch_from``), for a model
            soup (``benchmarks/branch_soup.py``). None: off.
        reseed: The seed of those draws from ``reseed_from`` on.
        completed_labels: Train (and score the val split) on every object's rectangles plus
            those between neighbouring proposals of a part
            (:mod:`s2g_bench.data.label_completion`), not the annotated proposals alone.
        init_from: A trained teacher (policy name or folder, or checkpoint JSON) whose weights
            this run starts from in place of ``seed``'s initial ones: the same network but for
            language, such as the no-language ablation, so that the words are learnt on a grasp
            network trained first without them (:func:`init_from_trained`). Weights it lacks
            (the decoder FiLMs of an ablation) keep their initial values, FiLMs the identity.
            The optimizer and schedule start afresh. None: off.
    """

    data: str
    out: str
    model: TeacherConfig = field(default_factory=TeacherConfig)
    epochs: int = 6
    batch_size: int = 32
    lr: float = 2e-3
    weight_decay: float = 1e-4
    text_weight_decay: float | None = None
    seed: int = 0
    threads: int = 2
    train_limit: int | None = None
    val_limit: int = 300
    hflip: bool = False
    vflip: bool = False
    affine_degrees: float = 0.0
    affine_zoom: float = 1.0
    group_commands: float = 0.0
    unnamed_categories: int = 0
    mask_weight: float = 1.0
    text_noise: float = 0.0
    distill_from: tuple[str, ...] = ()
    distill_weight: float = 1.0
    distill_novel: float = 0.0
    swa_start: int | None = None
    swa_every: int = 50
    reseed_from: int | None = None
    reseed: int = 1
    completed_labels: bool = False
    init_from: str | None = None

    def epoch_seed(self, epoch: int) -> int:
        """The seed of ``epoch``'s batch order and draws: ``reseed`` from ``reseed_from`` on."""
        if self.reseed_from is not None and epoch >= self.reseed_from:
            return self.reseed
        return self.seed

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["model"] = self.model.to_json()
        return d


# Training fields added after runs were stored, with the value those runs had.
_OLD_DEFAULTS = {
    "hflip": False,
    "vflip": False,
    "affine_degrees": 0.0,
    "affine_zoom": 1.0,
    "group_commands": 0.0,
    "unnamed_categories": 0,
    "mask_weight": 1.0,
    "text_noise": 0.0,
    "distill_from": [],
    "distill_weight": 1.0,
    "distill_novel": 0.0,
    "swa_start": None,
    "swa_every": 50,
    "reseed_from": None,
    "reseed": 1,
    "completed_labels": False,
    "init_from": None,
    "text_weight_decay": None,
}

# Fields that act only from ``swa_start`` or ``reseed_from`` on: a run may branch from a
# checkpoint of another run that differs in these alone, taken before either run's start.
_BRANCH_FIELDS = ("swa_start", "swa_every", "reseed_from", "reseed")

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
    times :func:`mask_loss` with a mask head; a two-stream teacher's is the mean of its paths'
    (each path learns to grasp alone, so their mean is an average of two detectors).

    Args:
        out: :meth:`Teacher.forward`'s output.
        maps: (B, 4, h, w) target maps; ``masks``: (B, h, w) bool, the target's pixels.
    """
    if "path_maps" in out:
        logits = out.get("path_masks", [None] * len(out["path_maps"]))
        paths = list(zip(out["path_maps"], logits, strict=True))
    else:
        paths = [(out["maps"], out.get("mask"))]
    total = 0.0
    for path_maps, logits in paths:
        total = total + map_loss(path_maps, maps)
        if logits is not None:
            total = total + mask_weight * mask_loss(logits, masks, maps)
    return total / len(paths)


def token_noise_factor(features: torch.Tensor) -> torch.Tensor:
    """(D, D) ``L`` with ``L @ L.T`` the covariance of ``features`` (N, D): ``z @ L.T`` for
    standard normal ``z`` (..., D) is noise shaped like the features' own spread."""
    values, vectors = torch.linalg.eigh(torch.cov(features.T).double())
    return (vectors * values.clamp(min=0).sqrt()).float()


def _same_run(stored: dict[str, Any], cfg: TrainConfig, ignore: tuple[str, ...] = ()) -> bool:
    """Whether a stored run's ``train_config`` is ``cfg`` (the run folder may have moved),
    apart from the fields in ``ignore``."""
    now = json.loads(json.dumps(cfg.to_json()))  # as stored: tuples become lists
    stored = {**_OLD_DEFAULTS, **stored, "out": cfg.out}
    for name in ignore:
        stored.pop(name, None)
        now.pop(name, None)
    # The model's missing fields get the values TeacherConfig.from_json gives old cards.
    model = TeacherConfig.from_json(stored.get("model", {})).to_json()
    stored["model"] = json.loads(json.dumps(model))
    return stored == now


def _lr_at(step: int, total: int, peak: float, hold_from: int | None = None) -> float:
    """Linear warm-up, then cosine decay to 0 at ``total``; held from step ``hold_from`` on."""
    if hold_from is not None:
        step = min(step, hold_from)
    warm = min(200, max(1, total // 10))
    if step < warm:
        return peak * (step + 1) / warm
    return 0.5 * peak * (1 + math.cos(math.pi * (step - warm) / max(1, total - warm)))


def text_side_weights(model: Teacher) -> list[torch.nn.Parameter]:
    """The weight matrices that read the words: every fusion's (attention projections, MLP,
    image projection; not its biases, norms or positions) and every FiLM linear's."""
    modules = [*model.fusions]
    for path in model.paths:
        modules += [path.film, *path.decoder_film]
    if model.cfg.mask_similarity:
        modules.append(model.similarity.text)
    return [p for m in modules for p in m.parameters() if p.ndim == 2]


def _optimizer(model: Teacher, cfg: TrainConfig) -> torch.optim.AdamW:
    """AdamW over every parameter; with ``text_weight_decay``, the text side's weight
    matrices (:func:`text_side_weights`) in a group of their own with that decay."""
    if cfg.text_weight_decay is None:
        return torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    text = text_side_weights(model)
    chosen = {id(p) for p in text}
    groups = [
        {"params": [p for p in model.parameters() if id(p) not in chosen]},
        {"params": text, "weight_decay": cfg.text_weight_decay},
    ]
    return torch.optim.AdamW(groups, lr=cfg.lr, weight_decay=cfg.weight_decay)


def _distill_targets(
    cfg: TrainConfig, model: Teacher
) -> tuple[torch.Tensor, torch.Tensor | None, list[str] | None]:
    """The ``distill_from`` teachers' mean maps on the train split (N, 5, h, w), after checking
    that they can teach ``model``; with ``distill_novel`` also their maps (N, 5, h, w) for each
    sample's novel instruction, and those instructions."""
    from s2g_bench.train.policy import load_teacher

    members = [load_teacher(name) for name in cfg.distill_from]
    check_members(model, members)
    targets = ensemble_targets(members, cfg.data, "train", cfg.train_limit)
    if cfg.distill_novel == 0:
        return targets, None, None
    every = []
    for split in ("train", "val", "test"):  # every split's words are excluded, unseen names too
        for s in GraspDataset(cfg.data, split, model.cfg.crop, model.cfg.map_scale).samples:
            every += [s["instruction"], s.get("instruction_heldout") or ""]
    words = novel_words(benchmark_words(every))
    texts = novel_instructions(len(targets), words, cfg.seed)
    novel = ensemble_targets(members, cfg.data, "train", cfg.train_limit, instructions=texts)
    return targets, novel, texts


def _mirror_targets(
    targets: torch.Tensor, image_index: torch.Tensor, flip: np.ndarray, vertical: bool = False
) -> torch.Tensor:
    """Distillation targets (B, 5, h, w) as the mirrored scenes ``flip`` (S,) would have them:
    the four grasp maps as :func:`mirror_grasp_maps`, the mask probability moved only."""
    maps = mirror_grasp_maps(targets[:, :4], image_index, flip, vertical=vertical)
    masks = mirror_masks(targets[:, 4:], image_index, flip, vertical=vertical)
    return torch.cat([maps, masks], dim=1)


def _check_branch_point(branch_from: Path, cfg: TrainConfig) -> None:
    """Checks that ``cfg``'s run passes through checkpoint ``branch_from`` of another run: the
    configs agree but for the fields of SWA and reseeding, and neither has begun in either run
    by then."""
    try:
        record = json.loads(Path(branch_from).read_text())
        stored, epoch = record["train_config"], record["epoch"]
    except (OSError, json.JSONDecodeError, KeyError) as exc:
        raise CheckpointError(f"{branch_from}: not a teacher checkpoint ({exc})") from exc
    if not _same_run(stored, cfg, ignore=_BRANCH_FIELDS):
        raise ConfigError(f"{branch_from} is from a run with another config; cannot branch")
    for field_name, what in (("swa_start", "SWA starts"), ("reseed_from", "reseeding starts")):
        for start in (stored.get(field_name), getattr(cfg, field_name)):
            if start is not None and epoch + 1 > start:
                raise ConfigError(
                    f"{branch_from} ends epoch {epoch}, after {what} at epoch {start}; "
                    "branch from an earlier checkpoint"
                )
    if epoch + 1 >= cfg.epochs:
        raise ConfigError(f"{branch_from} ends epoch {epoch}: nothing of {cfg.epochs} is left")


def init_from_trained(model: Teacher, source: str | Path) -> dict[str, Any]:
    """Loads a trained teacher's weights into ``model``, a network like it but for language.

    Args:
        model: The untrained network.
        source: A policy name or folder, or a training checkpoint's JSON.

    Returns:
        What was loaded: ``source``, the sha256 of its weights' bytes (safetensors of the
        state dict) and the names of ``model``'s weights it lacked (kept as initialised).

    Raises:
        ConfigError: the two architectures differ in more than ``use_language`` and
            ``decoder_film``, or the trained one has weights ``model`` lacks (its decoder FiLMs
            when ``model`` has none).
    """
    from safetensors.torch import save

    from s2g_bench.train.policy import load_teacher

    trained = load_teacher(source)
    language = ("use_language", "decoder_film")
    ours = {k: v for k, v in model.cfg.to_json().items() if k not in language}
    theirs = {k: v for k, v in trained.cfg.to_json().items() if k not in language}
    if ours != theirs:
        differ = sorted(k for k in ours if ours[k] != theirs.get(k))
        raise ConfigError(
            f"{source}: another architecture ({', '.join(differ)}); cannot start from it"
        )
    weights, own = trained.state_dict(), model.state_dict()
    extra = sorted(set(weights) - set(own))  # equal configs give equal shapes; only keys differ
    if extra:
        raise ConfigError(f"{source}: weights this network lacks: {extra[:5]}")
    model.load_state_dict(weights, strict=False)
    digest = hashlib.sha256(save({k: v.contiguous() for k, v in weights.items()})).hexdigest()
    return {"source": str(source), "sha256": digest, "kept": sorted(set(own) - set(weights))}


def train_teacher(
    cfg: TrainConfig, progress: bool = True, branch_from: str | Path | None = None
) -> Path:
    """Trains (or resumes) a teacher; returns the newest checkpoint's JSON path.

    Args:
        cfg: The run.
        progress: Show a progress bar.
        branch_from: A checkpoint JSON of another run to start from when ``cfg.out`` holds
            none yet (:func:`_check_branch_point` says which); ignored once the run has its own.
    """
    from tqdm import tqdm

    from s2g_bench.train.swa import WeightAverage, recompute_batchnorm

    if cfg.epochs < 1:
        raise ConfigError(f"epochs must be >= 1, got {cfg.epochs}")
    twd = cfg.text_weight_decay
    if twd is not None and not (math.isfinite(twd) and twd >= 0):
        raise ConfigError(f"text_weight_decay must be a finite number >= 0, got {twd}")
    if not (math.isfinite(cfg.text_noise) and cfg.text_noise >= 0):
        raise ConfigError(f"text_noise must be a finite number >= 0, got {cfg.text_noise}")
    if not (math.isfinite(cfg.distill_weight) and cfg.distill_weight >= 0):
        raise ConfigError(f"distill_weight must be a finite number >= 0, got {cfg.distill_weight}")
    if not (math.isfinite(cfg.affine_degrees) and 0 <= cfg.affine_degrees <= 180):
        raise ConfigError(f"affine_degrees must be in [0, 180], got {cfg.affine_degrees}")
    if not (math.isfinite(cfg.affine_zoom) and cfg.affine_zoom >= 1):
        raise ConfigError(f"affine_zoom must be a finite factor >= 1, got {cfg.affine_zoom}")
    if not 0 <= cfg.group_commands <= 1:
        raise ConfigError(f"group_commands must be a share in [0, 1], got {cfg.group_commands}")
    unnamed = unnamed_categories(cfg.unnamed_categories, cfg.seed)  # checks the count
    if not 0 <= cfg.distill_novel <= 1:
        raise ConfigError(f"distill_novel must be a share in [0, 1], got {cfg.distill_novel}")
    if cfg.distill_novel > 0 and not cfg.distill_from:
        raise ConfigError("distill_novel needs teachers to distil from (distill_from)")
    if cfg.distill_novel > 0 and cfg.model.two_stream:
        raise ConfigError("distill_novel is not supported for two-stream teachers")
    if cfg.swa_start is not None and not 1 <= cfg.swa_start < cfg.epochs:
        raise ConfigError(
            f"swa_start must be an epoch in [1, {cfg.epochs - 1}], got {cfg.swa_start}"
        )
    if cfg.swa_every < 1:
        raise ConfigError(f"swa_every must be >= 1 step, got {cfg.swa_every}")
    if cfg.reseed_from is not None and not 1 <= cfg.reseed_from < cfg.epochs:
        raise ConfigError(
            f"reseed_from must be an epoch in [1, {cfg.epochs - 1}], got {cfg.reseed_from}"
        )
    torch.set_num_threads(cfg.threads)
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    torch.manual_seed(cfg.seed)
    model = Teacher(cfg.model)
    optimizer = _optimizer(model, cfg)
    history: list[dict[str, Any]] = []
    start = 0
    average = WeightAverage()
    branched = initialised = None
    last = latest_checkpoint(out)
    if last is not None:
        # Configs first, so another architecture is named as such, not as unfitting weights.
        try:
            stored = json.loads(last.read_text())["train_config"]
        except (OSError, json.JSONDecodeError, KeyError):
            stored = None  # load_checkpoint names the problem
        if stored is not None and not _same_run(stored, cfg):
            raise ConfigError(f"{out} holds a run with another config; pick a new --out")
        record = load_checkpoint(last, model, optimizer)
        start, history = record["epoch"] + 1, record["history"]
        branched = record.get("branched_from")
        initialised = record.get("initialised_from")
        if cfg.swa_start is not None:  # the average so far (plain runs store none)
            tensors = read_checkpoint(last)[1]
            swa_state = {k[4:]: v for k, v in tensors.items() if k.startswith("swa.")}
            if swa_state:
                average.load_state_dict(swa_state)
    elif branch_from is not None:
        _check_branch_point(Path(branch_from), cfg)
        record = load_checkpoint(branch_from, model, optimizer)
        start, history = record["epoch"] + 1, record["history"]
        branched = {"checkpoint": str(branch_from), "epoch": record["epoch"]}
        branched["sha256"] = record["sha256"]
        initialised = record.get("initialised_from")
    if start == 0 and cfg.init_from is not None:
        initialised = init_from_trained(model, cfg.init_from)
    m = cfg.model
    train, val = (
        GraspDataset(cfg.data, split, m.crop, m.map_scale, limit, m.depth, cfg.completed_labels)
        for split, limit in (("train", cfg.train_limit), ("val", cfg.val_limit))
    )
    model.text_tokens(sorted({s["instruction"] for s in train.samples + val.samples}))  # warm cache
    if cfg.text_noise > 0 and cfg.model.use_language:
        tokens, mask = model.text_tokens(sorted({s["instruction"] for s in train.samples}))
        words = mask.clone()
        words[:, 0] = False  # [CLS] and [SEP] sit apart from the words; their spread is not names'
        words[torch.arange(len(mask)), mask.sum(1) - 1] = False
        noise_factor = cfg.text_noise * token_noise_factor(tokens[words])
    distill_targets, novel_targets, novel_texts = (
        _distill_targets(cfg, model) if cfg.distill_from else (None, None, None)
    )
    group_texts = (
        group_instructions(train.samples, train.scene_objects, cfg.seed)
        if cfg.group_commands > 0
        else None
    )
    unnamed_texts = unnamed_instructions(train.samples, unnamed, cfg.seed) if unnamed else None
    affine = cfg.affine_degrees > 0 or cfg.affine_zoom > 1
    steps_per_epoch = len(list(make_loader(train, cfg.batch_size, 0).batch_sampler))
    total = steps_per_epoch * cfg.epochs
    hold = None if cfg.swa_start is None else cfg.swa_start * steps_per_epoch
    for epoch in range(start, cfg.epochs):
        model.train()
        seed = cfg.epoch_seed(epoch)
        loader = make_loader(train, cfg.batch_size, seed=seed * 1000 + epoch)
        flips = np.random.default_rng([seed, epoch])
        vflips = np.random.default_rng([seed, epoch, 1])
        novel_draws = np.random.default_rng([seed, epoch, 3])
        affines = np.random.default_rng([seed, epoch, 4])
        group_draws = np.random.default_rng([seed, epoch, 5])
        noise = torch.Generator().manual_seed(
            int(np.random.default_rng([seed, epoch, 2]).integers(2**62))
        )
        t0, losses = time.time(), []
        bar = tqdm(loader, desc=f"epoch {epoch + 1}/{cfg.epochs}", disable=not progress)
        for k, batch in enumerate(bar):
            for group in optimizer.param_groups:
                group["lr"] = _lr_at(epoch * steps_per_epoch + k, total, cfg.lr, hold)
            images, maps, masks = batch["images"], batch["maps"], batch["target_masks"]
            texts = batch["instructions"]
            if group_texts is not None:
                asked = group_draws.random(len(texts)) < cfg.group_commands
                alt = [group_texts[i] for i in batch["index"].tolist()]
                pairs = zip(texts, alt, asked, strict=True)
                texts = [swap if ask and swap else text for text, swap, ask in pairs]
            if unnamed_texts is not None:  # after the group commands: never named at all
                alt = [unnamed_texts[i] for i in batch["index"].tolist()]
                texts = [swap or text for text, swap in zip(texts, alt, strict=True)]
            soft = None if distill_targets is None else distill_targets[batch["index"]]
            novel = None
            if novel_targets is not None:
                novel = torch.from_numpy(novel_draws.random(len(texts)) < cfg.distill_novel)
                pairs = zip(batch["index"].tolist(), novel.tolist(), strict=True)
                texts = [novel_texts[i] if n else t for (i, n), t in zip(pairs, texts, strict=True)]
                soft = torch.where(novel[:, None, None, None], novel_targets[batch["index"]], soft)
            if cfg.hflip:
                flip = flips.random(len(images)) < 0.5
                images, maps = mirror_batch(images, maps, batch["image_index"], flip, train.crop)
                masks = mirror_masks(masks, batch["image_index"], flip)
                if soft is not None:
                    soft = _mirror_targets(soft, batch["image_index"], flip)
            if cfg.vflip:
                flip = vflips.random(len(images)) < 0.5
                images, maps = mirror_batch(
                    images, maps, batch["image_index"], flip, train.crop, vertical=True
                )
                masks = mirror_masks(masks, batch["image_index"], flip, vertical=True)
                if soft is not None:
                    soft = _mirror_targets(soft, batch["image_index"], flip, vertical=True)
            if affine:
                turn, zoom = affine_draws(affines, len(images), cfg.affine_degrees, cfg.affine_zoom)
                index = batch["image_index"]
                images = affine_images(images, turn, zoom, train.crop)
                maps = affine_grasp_maps(maps, index, turn, zoom)
                masks = affine_masks(masks, index, turn, zoom)
                if soft is not None:
                    grasp = affine_grasp_maps(soft[:, :4], index, turn, zoom)
                    soft = torch.cat([grasp, affine_masks(soft[:, 4:], index, turn, zoom)], 1)
            tokens, mask = model.text_tokens(texts)
            if cfg.text_noise > 0 and cfg.model.use_language:
                draw = torch.randn(tokens.shape, generator=noise) @ noise_factor.T
                tokens = tokens + draw * mask[..., None]
            out_ = model(images, tokens, mask, image_index=batch["image_index"])
            if novel is None:
                loss = teacher_loss(out_, maps, masks, cfg.mask_weight)
            else:  # the ground truth only for the dataset's own instructions
                keep = ~novel
                known = {k: v[keep] for k, v in out_.items() if k in ("maps", "mask")}
                loss = (
                    teacher_loss(known, maps[keep], masks[keep], cfg.mask_weight)
                    * keep.float().mean()
                    if keep.any()
                    else torch.zeros(())
                )
            if soft is not None:
                loss = loss + cfg.distill_weight * distill_loss(out_, soft, maps)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            step = epoch * steps_per_epoch + k
            if hold is not None and step >= hold and (step - hold + 1) % cfg.swa_every == 0:
                average.add(model)
            losses.append(float(loss.detach()))
            bar.set_postfix(loss=f"{np.mean(losses[-50:]):.4f}")
        from s2g_bench.train.evaluate import evaluate_model

        entry: dict[str, Any] = {"epoch": epoch, "train_loss": float(np.mean(losses))}
        if hold is not None and epoch == cfg.epochs - 1:  # the run ends with the average
            entry["val_last_iterate"] = evaluate_model(model, val, progress=False)["aggregated"]
            if average.count == 0:  # fewer steps than swa_every: the last weights alone
                average.add(model)
            model.load_state_dict(average.weights(model))
            recompute_batchnorm(model, train, cfg.batch_size)
            entry["swa_snapshots"] = average.count
        entry["val"] = evaluate_model(model, val, progress=False)["aggregated"]
        entry["seconds"] = round(time.time() - t0, 1)
        entry["machine"] = machine_record()
        history.append(entry)
        print(json.dumps(history[-1]), flush=True)
        state = {"train_config": cfg.to_json(), "history": history}
        if branched is not None:
            state["branched_from"] = branched
        if initialised is not None:
            state["initialised_from"] = initialised
        extra = {f"swa.{k}": v for k, v in average.state_dict().items()} if hold is not None else {}
        last = save_checkpoint(out, epoch, model, optimizer, state, extra)
    if last is None:
        raise ConfigError(f"{out}: no epoch was trained")  # unreachable with epochs >= 1
    return last
