"""The one interface every benchmarked policy implements.

A policy sees one observation-like :class:`PolicyInput` at a time and returns a
:class:`PolicyOutput`: the top-1 grasp rectangle, optionally its maps and transcript, and two
latencies measured inside :meth:`GraspPolicy.act`. The evaluator (``s2g_bench.bench``) hands
the same input to every policy of a run, so they are timed side by side.

A new policy is a subclass of :class:`GraspPolicy` plus a loader
``load(name: str, folder: Path, card: dict) -> GraspPolicy`` that its card, ``card.json`` in the
policy's folder, names; the folder is ``policies/<name>/``, one an installed package's entry
point returns, or one given to ``evaluate --policy-dir`` (:mod:`s2g_bench.policies.registry`;
``docs/policies.md`` walks through each). Keys of the card the benchmark itself reads:

==================  ==========================================================================
``kind``            what the policy is (``"cascade"``, ``"text-oracle"``, ``"student"``...)
``description``     one line for the report
``speech_samples``  speech training samples the policy saw (reported; absent means "n/a")
``loader``          ``"module:function"``, the function that builds the policy
==================  ==========================================================================

Batches: :meth:`GraspPolicy.act_batch` scores a list of inputs in one call (the evaluator's
detection metric calls it with ``detection.batch_size`` inputs). By default it loops over
``act``; the learned policies override it to stack the images, text tokens, Whisper tokens and
decoder passes, in fixed chunks of :attr:`GraspPolicy.batch_size` (the last one padded by
repeating its last input), so an input's rectangle does not depend on the other inputs of the
call: the same item gets the same floats in any batch, unit or worker. A batched output's
``cls_ms`` is None and its ``grasp_ms`` is its share of the call's time; latency is timed on
single ``act`` calls only. :meth:`GraspPolicy.to` moves a policy's networks to a device
(:mod:`s2g_bench.device`).

Latencies, both from the moment ``act`` is called, in milliseconds:

* ``cls_ms``: speech or text in, to the fused [CLS] (for a cascade: transcription, text
  tokens, image encoder and fusion); None for a policy without one (oracle, random).
* ``grasp_ms``: to the rectangle (the maps decoded and post-processed), so ``grasp_ms >=
  cls_ms``.

What a policy sees depends on its modality, and the evaluator enforces it: every policy gets
the image, ``step`` and ``seed``; it hands each one :meth:`PolicyInput.visible_to` its
``modality``: ``text`` policies keep ``instruction`` (never the speech), ``speech`` policies keep
``speech`` (never the text), ``oracle`` policies see everything, the ground truth (``gt_rects``,
``gt_parts``, ``target_part``) included, and a ``none`` policy sees the image alone.

Multi-object episodes call ``act`` after each grasp, with ``step`` the number of the command's
objects held so far, until every named object is held or the attempts run out: ``instruction``
holds the whole command ("grasp the bear then the bottle"), from which a text policy may read
the part after ``step`` objects (:func:`s2g_bench.policies.teacher_policies.sub_command`), and
``speech`` is the one utterance of the whole command at every step, as the paper's robot hears
it (a suite's ``execution.speech_segments = "oracle"`` hands a clip of one target instead, for
analysis only).
"""

from __future__ import annotations

import abc
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from s2g_bench.errors import ConfigError

if TYPE_CHECKING:
    import torch

MODALITIES = ("text", "speech", "oracle", "none")


@dataclass(frozen=True)
class PolicyInput:
    """What a policy may look at for one grasp.

    Attributes:
        image: (H, W, 3) uint8 head-camera RGB (224x224 for the learned policies).
        instruction: The true command text (``text`` and ``oracle`` policies; "" for others).
        speech: (N,) float32 waveform of the spoken command (the whole command at every step
            of a sequence), or None when no policy of the run listens (``speech`` and
            ``oracle`` policies; None for others).
        sample_rate: Rate of ``speech``, Hz.
        gt_rects: (K, 5) ground-truth rectangles of the current target (``oracle`` only).
        gt_parts: Part name of each ``gt_rects`` row.
        target_part: The part the command names, "" for none (``oracle`` only).
        step: Objects of a sequence command held so far (0 for one target).
        seed: Seed for the policy's own randomness for this grasp, fixed by the evaluator from
            (suite seed, re-run, item), so results do not depend on the order of calls.
    """

    image: np.ndarray
    instruction: str = ""
    speech: np.ndarray | None = None
    sample_rate: int = 16_000
    gt_rects: np.ndarray = field(default_factory=lambda: np.zeros((0, 5), np.float32))
    gt_parts: tuple[str, ...] = ()
    target_part: str = ""
    step: int = 0
    seed: int = 0

    def visible_to(self, modality: str) -> PolicyInput:
        """What a policy of ``modality`` may look at: the image, ``step``, ``seed`` and
        ``sample_rate``, plus the instruction (``text``), the speech (``speech``) or
        everything (``oracle``); the rest is emptied to its default."""
        if modality == "oracle":
            return self
        if modality not in MODALITIES:
            raise ConfigError(f"modality must be one of {MODALITIES}, got {modality!r}")
        return PolicyInput(
            self.image,
            instruction=self.instruction if modality == "text" else "",
            speech=self.speech if modality == "speech" else None,
            sample_rate=self.sample_rate,
            step=self.step,
            seed=self.seed,
        )


@dataclass(frozen=True)
class PolicyOutput:
    """One grasp decision.

    Attributes:
        rect: (5,) float32 ``[cx, cy, angle, width, height]``, image pixels and radians.
        maps: (4, h, w) float32 predicted maps (quality, cos 2theta, sin 2theta, width) over
            the policy's crop, or None.
        transcript: What an ASR heard, for cascades; None otherwise.
        cls_ms: Milliseconds from input to the fused [CLS]; None without one.
        grasp_ms: Milliseconds from input to ``rect``.
    """

    rect: np.ndarray
    maps: np.ndarray | None = None
    transcript: str | None = None
    cls_ms: float | None = None
    grasp_ms: float = 0.0

    def __post_init__(self) -> None:
        rect = np.asarray(self.rect, np.float32).reshape(-1)
        if rect.shape != (5,):
            raise ConfigError(f"a policy's rect must have 5 values, got shape {rect.shape}")
        object.__setattr__(self, "rect", rect)


class GraspPolicy(abc.ABC):
    """Base of every benchmarked policy.

    Args:
        name: The registry name (``"whisper-cascade"``...).
        modality: What it listens to: ``"text"``, ``"speech"``, ``"oracle"`` (ground truth) or
            ``"none"``.
        card: The policy's ``card.json``.
    """

    def __init__(self, name: str, modality: str, card: dict[str, Any] | None = None) -> None:
        if modality not in MODALITIES:
            raise ConfigError(f"modality must be one of {MODALITIES}, got {modality!r}")
        self.name, self.modality, self.card = name, modality, dict(card or {})

    @property
    def speech_samples(self) -> int | None:
        """Speech training samples from the card, or None when it gives none."""
        n = self.card.get("speech_samples")
        return None if n is None else int(n)

    @abc.abstractmethod
    def act(self, inp: PolicyInput) -> PolicyOutput:
        """The grasp for one input (see the module docstring for the timings)."""

    batch_size: int = 16  # the chunk a batched network runs on (act_batch pads to it)

    @property
    def batches(self) -> bool:
        """Whether the policy scores batches its own way (overrides :meth:`act_batch`)."""
        return type(self).act_batch is not GraspPolicy.act_batch

    def act_batch(self, inps: Sequence[PolicyInput]) -> list[PolicyOutput]:
        """The grasps for several inputs, in order (see the module docstring); by default
        one :meth:`act` call each."""
        return [self.act(inp) for inp in inps]

    def to(self, device: str | torch.device) -> GraspPolicy:
        """Moves the policy's networks to ``device`` (nothing to move by default); returns
        the policy."""
        return self

    def clear_caches(self) -> None:  # noqa: B027  (an optional hook, not abstract)
        """Forgets what the policy keeps between calls (transcripts, Whisper tokens), to time
        cold calls (``benchmarks/throughput.py``); nothing by default."""

    def warm_up(self, inp: PolicyInput) -> None:
        """One untimed call, so that lazy loading (text encoder, ASR) is not counted as
        latency, and one batched call for a policy that :attr:`batches`; the evaluator calls
        it once per process with a spoken "grasp the mug"."""
        self.act(inp)
        if self.batches:
            self.act_batch([inp, inp])

    def close(self) -> None:  # noqa: B027  (an optional hook, not abstract)
        """Releases what the policy holds (nothing by default)."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, modality={self.modality!r})"


def elapsed_ms(start: float) -> float:
    """Milliseconds since ``start`` (a :func:`time.perf_counter` value)."""
    return (time.perf_counter() - start) * 1e3
