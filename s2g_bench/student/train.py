"""Training the student: L_grasp + lambda_KD * (1 - cos(student [CLS], teacher [CLS])).

The shipped students hear the training voice only, each clip speed-perturbed and put through a
random noisy condition on the fly (:func:`~s2g_bench.student.speech_data.augmented`, seeded per
(seed, epoch, sample)). ``voices`` makes a voice-diverse student: each sample's command (and
each KD-only command) is heard in one voice drawn from that list per sample
(:func:`~s2g_bench.student.speech_data.drawn_voice`), and ``speaker_augment`` sends that share
of the clips through a drawn speaker augmentation
(:mod:`~s2g_bench.speech.speaker_augment`) before the room; both off, training is bit for bit
what it was before they existed. Besides the grasp samples' commands it hears KD-only
commands (by default over every category's names and parts, the unseen ones included; see
:mod:`~s2g_bench.student.vocabulary`; ``vocabulary_share`` of them per speech sample):
command ``v`` is paired with train sample ``v``'s image, rides in that sample's batch, and
adds its [CLS] term to L_KD (no grasp label), so the projector learns names beyond the seen
categories' without an unseen object's image or grasp.
lambda_KD follows an off-ramp: ``kd_weight`` for the first ``kd_hold`` of the steps, then a
linear fall to 0 at the last step, so alignment leads and the grasp loss finishes.

``query_kd_weight`` > 0 adds the fusion's image-free [CLS] query to L_KD (0.3 in the shipped
recipes; 0 is the paper's loss). The teacher is frozen and sees clean images, so every training
sample's [CLS] (and query) is computed once, before the first epoch, and only those (N, 384)
tables are kept. The shipped students' configs are data: ``recipes/speech2grasp*.toml``; what
else was tried is in ``docs/experiments/students.md``.

Like the teacher's run, ``train_student`` resumes from the newest checkpoint in ``cfg.out``
(same config required) and repeats an uninterrupted run's batches and augmentations.
"""

from __future__ import annotations

import json
import resource
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from s2g_bench.configs import config_from_dict
from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.errors import ConfigError
from s2g_bench.seeding import stable_seed
from s2g_bench.student.kd import TeacherTargets, kd_lambda, kd_loss, teacher_cls_table
from s2g_bench.student.model import Student, StudentConfig, speech_tokens
from s2g_bench.student.speech_data import augmented, drawn_voice, ensure_speech, sample_speech
from s2g_bench.student.vocabulary import category_speech, with_sequences
from s2g_bench.train.checkpoint import (
    latest_checkpoint,
    load_checkpoint,
    machine_record,
    save_checkpoint,
)
from s2g_bench.train.teacher import lr_at, map_loss


@dataclass(frozen=True)
class StudentTrainConfig:
    """How the student is trained.

    Attributes:
        data: Dataset folder (from ``s2g-bench generate``).
        out: Run folder for checkpoints and the log.
        teacher: The teacher's policy name or folder.
        model: What the student changes (``use_dwt=False`` for the ablation).
        speech_samples: Train samples with speech (the first N of the train split).
        epochs: Passes over those samples.
        batch_size: Samples a batch (whole scenes).
        lr: Peak AdamW learning rate of the projector (warm-up, cosine decay).
        stage_lr_scale: The first encoder stages' rate as a share of ``lr`` (they are only
            lightly fine-tuned, to keep the teacher's features).
        weight_decay: AdamW weight decay.
        kd_weight: lambda_KD before the off-ramp.
        kd_hold: Share of the steps at ``kd_weight`` before the linear fall to 0.
        query_kd_weight: Weight, inside the KD term, of the fusion's image-free [CLS] query
            (:meth:`~s2g_bench.models.fusion.Fusion.query`): the squared error of the
            student's against the teacher's text's, relative to the latter's squared norm
            (0: the paper's KD on the fused [CLS] alone; see the module docstring).
        p_clean: Probability that a training clip stays clean.
        speed_perturb: Training clips play at a speed drawn in [1 - s, 1 + s] (0: off).
        vocabulary_share: KD-only commands over the categories' names per speech sample (0 to
            1); see :mod:`~s2g_bench.student.vocabulary`.
        voices: Voices (names or sets, ``["training", "diverse"]``) each sample's command is
            heard in, one drawn per sample; empty: each sample's own voice (``joe``).
        speaker_augment: Probability that a training clip goes through a speaker augmentation
            (tempo, pitch, formants, VTLP, tilt, microphone, codec; 0: off).
        sequence_share: Share of the KD-only commands said as a two-name sequence naming the
            paired image's target (:func:`~s2g_bench.student.vocabulary.with_sequences`; 0: off).
        seed: Initialisation, batch-order and augmentation seed.
        threads: torch CPU threads.
        val_limit: Val samples scored after each epoch (clean speech).
    """

    data: str
    out: str
    teacher: str = "teacher"
    model: StudentConfig = field(default_factory=StudentConfig)
    speech_samples: int = 4000
    epochs: int = 6
    batch_size: int = 32
    lr: float = 1e-3
    stage_lr_scale: float = 0.1
    weight_decay: float = 1e-4
    kd_weight: float = 10.0
    kd_hold: float = 0.5
    query_kd_weight: float = 0.3
    p_clean: float = 0.2
    speed_perturb: float = 0.1
    vocabulary_share: float = 1.0
    seed: int = 0
    threads: int = 2
    val_limit: int = 300
    voices: tuple[str, ...] = ()
    speaker_augment: float = 0.0
    sequence_share: float = 0.0

    def __post_init__(self) -> None:
        if self.epochs < 1 or self.speech_samples < 1:
            raise ConfigError("epochs and speech_samples must be >= 1")
        if not 0.0 <= self.vocabulary_share <= 1.0:
            raise ConfigError(f"vocabulary_share must be in [0, 1], got {self.vocabulary_share}")
        if not 0.0 <= self.speed_perturb < 0.5:
            raise ConfigError(f"speed_perturb must be in [0, 0.5), got {self.speed_perturb}")
        if self.query_kd_weight < 0.0:
            raise ConfigError(f"query_kd_weight must be >= 0, got {self.query_kd_weight}")
        if not 0.0 <= self.kd_hold <= 1.0:
            raise ConfigError(f"kd_hold must be in [0, 1], got {self.kd_hold}")
        if not 0.0 <= self.speaker_augment <= 1.0:
            raise ConfigError(f"speaker_augment must be in [0, 1], got {self.speaker_augment}")
        if not 0.0 <= self.sequence_share <= 1.0:
            raise ConfigError(f"sequence_share must be in [0, 1], got {self.sequence_share}")
        if isinstance(self.voices, str):
            raise ConfigError(f"voices must be a list of names or sets, got {self.voices!r}")
        if self.voices:
            from s2g_bench.speech.voices import resolve_voices

            resolve_voices(self.voices)  # UnknownObjectError naming the known voices

    @property
    def heard_voices(self) -> tuple[str, ...]:
        """The voices ``voices`` names, sets expanded (empty: each sample's own)."""
        from s2g_bench.speech.voices import resolve_voices

        return resolve_voices(self.voices) if self.voices else ()

    @property
    def vocabulary_samples(self) -> int:
        """KD-only vocabulary commands (the first of :func:`category_speech`'s list)."""
        return int(round(self.vocabulary_share * self.speech_samples))

    def to_json(self) -> dict[str, Any]:
        """The config as JSON; ``voices``, ``speaker_augment`` and ``sequence_share`` only when
        set, so the shipped cards' and checkpoints' configs read as they were written."""
        d = asdict(self)
        d["model"] = self.model.to_json()
        if not self.voices:
            del d["voices"]
        if not self.speaker_augment:
            del d["speaker_augment"]
        if not self.sequence_share:
            del d["sequence_share"]
        return d

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> StudentTrainConfig:
        """The config of a checkpoint, card or recipe (``model`` as :meth:`StudentConfig.to_json`).

        Raises:
            ConfigError: a field this trainer does not have.
        """
        model = StudentConfig.from_json(d.get("model", {}))
        return config_from_dict(cls, {**d, "model": model}, "student training config")


def peak_rss_mb() -> float:
    """Peak resident memory of this process so far, MiB (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def batch_clips(
    cfg: StudentTrainConfig,
    train: GraspDataset,
    vocab: list[dict[str, Any]],
    batch: dict[str, Any],
    epoch: int,
) -> tuple[list[np.ndarray], list[int]]:
    """The batch's augmented clips: its items', then a vocabulary command's for every item
    ``i`` below ``len(vocab)`` (command ``i`` goes with item ``i``'s image), each seeded by
    (seed, epoch, item) so a resumed run hears the same; and those items' batch positions."""
    idx = batch["index"].tolist()
    heard = [j for j, i in enumerate(idx) if i < len(vocab)]
    voices = cfg.heard_voices
    items = [
        augmented(
            sample_speech(train.samples[i], drawn_voice(voices, cfg.seed, "item", i)),
            stable_seed(cfg.seed, epoch, i),
            cfg.p_clean,
            cfg.speed_perturb,
            cfg.speaker_augment,
        )
        for i in idx
    ]
    commands = [
        augmented(
            sample_speech(
                {"speech": vocab[idx[j]]}, drawn_voice(voices, cfg.seed, "vocabulary", idx[j])
            ),
            stable_seed(cfg.seed, epoch, "vocabulary", idx[j]),
            cfg.p_clean,
            cfg.speed_perturb,
            cfg.speaker_augment,
        )
        for j in heard
    ]
    return items + commands, heard


def batch_losses(
    cfg: StudentTrainConfig,
    student: Student,
    targets: TeacherTargets,
    batch: dict[str, Any],
    clips: list[np.ndarray],
    heard: list[int],
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor | None]:
    """The grasp loss, L_KD and its query term (None with ``query_kd_weight`` 0) of a batch.

    Args:
        cfg: The run's config.
        student: The student being trained.
        targets: The teacher's side of L_KD.
        batch: The loader's batch (B items).
        clips: :func:`batch_clips`' B item clips, then one clip per vocabulary command.
        heard: Positions in the batch of the items whose images the vocabulary commands share.
    """
    vocab_ids = batch["index"][heard]
    tokens = speech_tokens(clips, cfg.model.k_utter, student.device)
    image_index = batch["image_index"]
    said_image = torch.cat([image_index, image_index[heard]])
    feats = student.encode_image(batch["images"])
    item_feats = [f[said_image] for f in feats]
    query = target_query = None
    if cfg.query_kd_weight:
        cls, query = student.speech_cls_and_query(item_feats, tokens)
    else:
        cls = student.speech_cls(item_feats, tokens)
    maps = student.decode([f[image_index] for f in feats], cls[: len(image_index)])
    grasp = map_loss(maps, batch["maps"].to(maps.device))
    if query is not None:
        target_query = targets.query(batch, vocab_ids).to(maps.device)
    target_cls = targets.cls(batch, vocab_ids).to(maps.device)
    kd, q_kd = kd_loss(cls, target_cls, query, target_query, cfg.query_kd_weight)
    return grasp, kd, q_kd


def _optimizer(student: Student, cfg: StudentTrainConfig) -> torch.optim.AdamW:
    """AdamW over the projector (``lr``) and the trained stages (``stage_lr_scale`` of it)."""
    stages = [p for m in student.trained_modules()[1:] for p in m.parameters()]
    groups = [
        {"params": list(student.projector.parameters()), "lr_scale": 1.0},
        {"params": stages, "lr_scale": cfg.stage_lr_scale},
    ]
    return torch.optim.AdamW(groups, lr=cfg.lr, weight_decay=cfg.weight_decay)


def _resume(
    out: Path, cfg: StudentTrainConfig, student: Student, optimizer: torch.optim.Optimizer
) -> tuple[int, list[dict[str, Any]]]:
    """The next epoch and the history of the run in ``out`` (0 and [] for a new run), its
    weights and optimizer state loaded.

    Raises:
        ConfigError: ``out`` holds a run with another config.
    """
    last = latest_checkpoint(out)
    if last is None:
        return 0, []
    record = load_checkpoint(last, student, optimizer)
    now = json.loads(json.dumps(cfg.to_json()))
    if {**record["train_config"], "out": cfg.out} != now:
        raise ConfigError(f"{out} holds a run with another config; pick a new --out")
    return record["epoch"] + 1, record["history"]


def train_student(cfg: StudentTrainConfig, progress: bool = True, device: str = "cpu") -> Path:
    """Trains (or resumes) a student; returns the newest checkpoint's JSON path.

    ``device``: where the student and its Whisper encoder run
    (:func:`~s2g_bench.device.resolve_device`); it is built from the teacher on the CPU first
    and the teacher's [CLS] tables are computed there, so a CPU run is unchanged by it.
    """
    from tqdm import tqdm

    from s2g_bench.device import resolve_device
    from s2g_bench.student.evaluate import evaluate_student
    from s2g_bench.train.policy import load_teacher

    torch.set_num_threads(cfg.threads)
    dev = resolve_device(device)
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    teacher = load_teacher(cfg.teacher)
    torch.manual_seed(cfg.seed)
    student = Student.from_teacher(teacher, cfg.model).to(dev)  # a no-op on the CPU
    optimizer = _optimizer(student, cfg)
    start, history = _resume(out, cfg, student, optimizer)
    last = latest_checkpoint(out)
    crop, scale = teacher.cfg.crop, teacher.cfg.map_scale
    train = GraspDataset(cfg.data, "train", crop, scale, cfg.speech_samples)
    if len(train) < cfg.speech_samples:
        raise ConfigError(
            f"{cfg.data} has {len(train)} train samples, fewer than {cfg.speech_samples}"
        )
    val = GraspDataset(cfg.data, "val", crop, scale, cfg.val_limit)
    voice = train.samples[0]["speech"]["voice"]
    vocab = category_speech(cfg.vocabulary_samples, voice, cfg.seed)
    vocab = with_sequences(vocab, train.samples, cfg.sequence_share, cfg.seed)
    vocab_texts = [v["text"] for v in vocab]
    if not cfg.voices:
        ensure_speech(train.samples + [{"speech": v} for v in vocab], progress=progress)
    ensure_speech(val.samples, progress=progress)  # val stays in its own voice
    if cfg.voices:  # each sample's clip in its drawn voice instead
        drawn = [drawn_voice(cfg.heard_voices, cfg.seed, "item", i) for i in range(len(train))]
        drawn += [
            drawn_voice(cfg.heard_voices, cfg.seed, "vocabulary", i) for i in range(len(vocab))
        ]
        ensure_speech(
            train.samples + [{"speech": v} for v in vocab], progress=progress, drawn=drawn
        )
    val_teacher = teacher_cls_table(teacher, val)
    t_setup = time.time()
    targets = TeacherTargets(cfg, teacher, train, vocab_texts, progress)
    del teacher  # only the tables are kept
    setup_seconds = time.time() - t_setup
    steps_per_epoch = len(make_loader(train, cfg.batch_size, 0))  # its batch_sampler's length
    total = steps_per_epoch * cfg.epochs
    for epoch in range(start, cfg.epochs):
        student.train()
        loader = make_loader(train, cfg.batch_size, seed=cfg.seed * 1000 + epoch)
        t0, logs, query_logs = time.time(), [], []
        bar = tqdm(loader, desc=f"epoch {epoch + 1}/{cfg.epochs}", disable=not progress)
        for k, batch in enumerate(bar):
            step = epoch * steps_per_epoch + k
            for group in optimizer.param_groups:
                group["lr"] = lr_at(step, total, cfg.lr) * group["lr_scale"]
            clips, heard = batch_clips(cfg, train, vocab, batch, epoch)
            grasp, kd, q_kd = batch_losses(cfg, student, targets, batch, clips, heard)
            if q_kd is not None:
                query_logs.append(float(q_kd.detach()))
            lam = kd_lambda(step, total, cfg.kd_weight, cfg.kd_hold)
            loss = grasp + lam * kd
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            logs.append((float(grasp.detach()), float(kd.detach())))
            recent = np.mean(logs[-50:], axis=0)
            bar.set_postfix(grasp=f"{recent[0]:.4f}", kd=f"{recent[1]:.4f}", lam=f"{lam:.2f}")
        metrics = evaluate_student(student, val, teacher_cls=val_teacher)["aggregated"]
        grasp_mean, kd_mean = np.mean(logs, axis=0)
        history.append(
            {
                "epoch": epoch,
                "grasp_loss": float(grasp_mean),
                "kd_loss": float(kd_mean),
                **({"query_kd_loss": float(np.mean(query_logs))} if query_logs else {}),
                "val": metrics,
                "seconds": round(time.time() - t0, 1),
                "setup_seconds": round(setup_seconds, 1),
                "peak_rss_mb": round(peak_rss_mb(), 1),
                "machine": machine_record(),
                **({"device": str(dev)} if dev.type != "cpu" else {}),  # CPU records as before
            }
        )
        print(json.dumps(history[-1]), flush=True)
        last = save_checkpoint(
            out, epoch, student, optimizer, {"train_config": cfg.to_json(), "history": history}
        )
    if last is None:
        raise ConfigError(f"{out}: no epoch was trained")  # unreachable with epochs >= 1
    return last
