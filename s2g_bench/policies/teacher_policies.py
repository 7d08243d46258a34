"""Policies built on the text teacher: the text oracle and the ASR cascades.

``text-oracle`` feeds the teacher the true command; ``whisper-cascade`` and
``pocketsphinx-cascade`` transcribe the speech first and feed it the transcript. Their cards
name the detector (a teacher policy folder such as ``teacher``) and, for a cascade, the ASR
(see :mod:`s2g_bench.speech.asr`)::

    {"kind": "cascade", "asr": "whisper", "detector": "teacher"}
"""

from __future__ import annotations

import hashlib
import re
import time
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
import torch

from s2g_bench.errors import ConfigError
from s2g_bench.policies.base import GraspPolicy, PolicyInput, PolicyOutput, elapsed_ms

IMAGE_SIZE = 224  # the teacher's input side, pixels
# Connectors of the sequence templates ("then", "and then", "and after that"), longest first.
_CONNECTOR = re.compile(r"\s+(?:and\s+after\s+that|and\s+then|then|after\s+that)\s+")


def sub_command(text: str, step: int) -> str:
    """The command for target ``step`` of a (possibly sequence) command, normalised.

    Lowercases and drops punctuation other than hyphens and apostrophes (an ASR's "Grasp the
    mug." is the grammar's "grasp the mug"), then splits a sequence at its connectors:
    ``sub_command("grasp the bear then the bottle", 1) == "grasp the bottle"``. A command
    without a connector is returned whole; a step past the end (an ASR may drop a connector)
    gives the last part.
    """
    clean = " ".join(re.sub(r"[^a-z0-9'\- ]+", " ", text.lower()).split())
    parts = _CONNECTOR.split(clean)
    if len(parts) == 1:
        return clean
    part = parts[min(step, len(parts) - 1)]
    return part if step == 0 else f"grasp {part}"  # later parts lack the verb: "the bottle"


@lru_cache(maxsize=4)
def _teacher(name: str):
    from s2g_bench.train.policy import load_teacher

    return load_teacher(name)


def image_batch(policy: str, image: np.ndarray) -> torch.Tensor:
    """(1, 3, 224, 224) uint8 tensor of a (224, 224, 3) image; ConfigError for another size."""
    if image.shape != (IMAGE_SIZE, IMAGE_SIZE, 3):
        raise ConfigError(
            f"policy {policy!r} needs a {IMAGE_SIZE}x{IMAGE_SIZE} RGB image, got "
            f"{image.shape}; evaluate it at resolution {IMAGE_SIZE}"
        )
    return torch.from_numpy(np.ascontiguousarray(image)).permute(2, 0, 1)[None]


class TeacherPolicy(GraspPolicy):
    """The teacher on the true text (``asr=None``) or on an ASR's transcript.

    Args:
        name: Registry name.
        card: The policy's card.
        teacher: A :class:`~s2g_bench.models.teacher.Teacher` in eval mode.
        asr: A transcriber (``transcribe(audio, rate) -> str``), None for the text oracle.
    """

    def __init__(self, name: str, card: dict[str, Any], teacher: Any, asr: Any = None) -> None:
        super().__init__(name, "text" if asr is None else "speech", card)
        self.teacher, self.asr = teacher, asr
        # Transcripts by waveform digest, with the time they took: the speech of a
        # sequence command, or shared between conditions that differ only in camera
        # noise, is transcribed once but reported at its measured cost.
        self._heard: dict[str, tuple[str, float]] = {}

    def _transcribe(self, speech: np.ndarray | None, rate: int) -> tuple[str, float]:
        if speech is None:
            raise ConfigError(f"policy {self.name!r} listens to speech but got none")
        key = hashlib.sha1(np.ascontiguousarray(speech).tobytes()).hexdigest() + str(rate)
        if key not in self._heard:
            start = time.perf_counter()
            text = self.asr.transcribe(speech, rate)
            if len(self._heard) > 256:  # bounded: only recent clips recur
                self._heard.clear()
            self._heard[key] = (text, elapsed_ms(start))
        return self._heard[key]

    @torch.no_grad()
    def act(self, inp: PolicyInput) -> PolicyOutput:
        from s2g_bench.grasp.maps import maps_to_image_rects

        image = image_batch(self.name, inp.image)  # checked before paying for the ASR
        asr_ms, transcript = 0.0, None
        if self.asr is not None:
            transcript, asr_ms = self._transcribe(inp.speech, inp.sample_rate)
        start = time.perf_counter()  # after the ASR, whose time is counted in asr_ms
        command = sub_command(inp.instruction if transcript is None else transcript, inp.step)
        feats = self.teacher.encode_image(image)
        # One text a call: batching texts pads them, which shifts MiniLM's features a little.
        tokens, mask = self.teacher.text_tokens([command])
        cls = self.teacher.encode_cls(feats, tokens, mask)
        cls_ms = elapsed_ms(start) + asr_ms
        maps = self.teacher.decode(feats, cls).cpu().numpy()  # (1, 4, h, w)
        rect = maps_to_image_rects(maps, self.teacher.cfg)[0]
        return PolicyOutput(rect, maps[0], transcript, cls_ms, elapsed_ms(start) + asr_ms)

    def act_batch(self, inps: Sequence[PolicyInput]) -> list[PolicyOutput]:
        """The grasps of several inputs: each clip transcribed (once per waveform), the
        distinct images encoded once, the commands' tokens, [CLS] and maps stacked, once per
        distinct (image, command)
        (:func:`~s2g_bench.policies.batching.detect_batch`); ``grasp_ms`` is each input's
        share of the call."""
        from s2g_bench.policies.batching import detect_batch

        if not inps:
            return []
        start = time.perf_counter()
        for inp in inps:
            image_batch(self.name, inp.image)  # the size check, before paying for the ASR
        heard = [
            None if self.asr is None else self._transcribe(i.speech, i.sample_rate)[0] for i in inps
        ]
        commands = [
            sub_command(i.instruction if t is None else t, i.step)
            for i, t in zip(inps, heard, strict=True)
        ]

        def tokens_fn(pairs: list[int]) -> tuple[torch.Tensor, torch.Tensor]:
            return self.teacher.text_tokens([commands[p] for p in pairs], batched=True)

        images = [i.image for i in inps]
        maps, rects = detect_batch(self.teacher, images, tokens_fn, self.batch_size, commands)
        share = elapsed_ms(start) / len(inps)
        return [PolicyOutput(rects[k], maps[k], heard[k], None, share) for k in range(len(inps))]

    def clear_caches(self) -> None:
        """Forgets the transcripts (the shared text encoder's features are its own)."""
        self._heard.clear()

    def to(self, device: str | torch.device) -> TeacherPolicy:
        """Moves the teacher (shared by the policies of one detector) to ``device``."""
        self.teacher.to(device)
        return self


def load(name: str, folder: Path, card: dict[str, Any]) -> TeacherPolicy:
    """The loader for ``text-oracle`` and the cascades (see the module docstring)."""
    kind = card.get("kind")
    detector = card.get("detector")
    if not isinstance(detector, str):
        raise ConfigError(f"{folder}/card.json: 'detector' must name a teacher policy folder")
    if kind == "text-oracle":
        return TeacherPolicy(name, card, _teacher(detector))
    if kind == "cascade":
        from s2g_bench.sim.catalog import load_categories
        from s2g_bench.speech.asr import get_transcriber

        asr = get_transcriber(str(card.get("asr")), load_categories())
        return TeacherPolicy(name, card, _teacher(detector), asr)
    raise ConfigError(f"{folder}/card.json: kind must be 'text-oracle' or 'cascade', got {kind!r}")
