"""``speech2grasp`` and its ablations: the student hearing the command through Whisper.

The student takes the spoken command as it is: for a sequence, the evaluator hands it the clip
of the current target's command (it cannot split a waveform at "then" the way a cascade splits
a transcript).

On the batched path (:meth:`StudentPolicy.act_batch`) the Whisper encoder still runs on each
clip alone, on its own length plus 1 s, exactly as ``act`` runs it (padding clips to a common
length would change what attention sees; on a CPU the encoder's matrix products are already
large enough that stacking clips gains under 10%), and its tokens are kept by waveform, so the
conditions that share a clip (camera levels) and the latency call before the batch encode it
once; the projector, fusion and decoder run stacked
(:func:`~s2g_bench.policies.batching.detect_batch`).
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch

from s2g_bench.errors import ConfigError
from s2g_bench.policies.base import GraspPolicy, PolicyInput, PolicyOutput, elapsed_ms
from s2g_bench.policies.teacher_policies import image_batch


class StudentPolicy(GraspPolicy):
    """A shipped :class:`~s2g_bench.student.model.Student` behind the policy interface."""

    def __init__(self, name: str, card: dict[str, Any], student: Any) -> None:
        super().__init__(name, "speech", card)
        self.student = student
        self._tokens: dict[str, torch.Tensor] = {}  # (K + 1, 384) Whisper tokens by waveform

    def _encoder(self):
        from s2g_bench.speech.whisper_encoder import get_encoder

        return get_encoder(self.student.student_cfg.k_utter, device=str(self.student.device))

    def _speech(self, inp: PolicyInput) -> np.ndarray:
        if inp.speech is None:
            raise ConfigError(f"policy {self.name!r} listens to speech but got none")
        return inp.speech

    @staticmethod
    def _key(speech: np.ndarray, rate: int) -> str:
        return hashlib.sha1(np.ascontiguousarray(speech).tobytes()).hexdigest() + str(rate)

    def _keep(self, key: str, tokens: torch.Tensor) -> None:
        if len(self._tokens) > 256:  # bounded: only recent clips recur
            self._tokens.clear()
        self._tokens[key] = tokens

    @torch.no_grad()
    def act(self, inp: PolicyInput) -> PolicyOutput:
        from s2g_bench.grasp.maps import maps_to_image_rects

        speech = self._speech(inp)
        encoder = self._encoder()
        start = time.perf_counter()
        tokens = encoder(speech, inp.sample_rate)[None]  # (1, K + 1, 384)
        feats = self.student.encode_image(image_batch(self.name, inp.image))
        cls = self.student.speech_cls(feats, tokens)
        cls_ms = elapsed_ms(start)
        maps = self.student.decode(feats, cls).cpu().numpy()
        rect = maps_to_image_rects(maps, self.student.cfg)[0]
        self._keep(self._key(speech, inp.sample_rate), tokens[0])  # untimed, for act_batch
        return PolicyOutput(rect, maps[0], None, cls_ms, elapsed_ms(start))

    @torch.no_grad()
    def act_batch(self, inps: Sequence[PolicyInput]) -> list[PolicyOutput]:
        """The grasps of several inputs (see the module docstring); ``grasp_ms`` is each
        input's share of the call."""
        from s2g_bench.policies.batching import detect_batch

        if not inps:
            return []
        start = time.perf_counter()
        for inp in inps:
            image_batch(self.name, inp.image)  # the size check
        encoder, tokens, keys = self._encoder(), [], []
        for inp in inps:
            speech = self._speech(inp)
            keys.append(self._key(speech, inp.sample_rate))
            if keys[-1] not in self._tokens:
                self._keep(keys[-1], encoder(speech, inp.sample_rate))
            tokens.append(self._tokens[keys[-1]])
        heard = torch.stack(tokens)  # (N, K + 1, 384)

        def tokens_fn(pairs: list[int]) -> tuple[torch.Tensor, torch.Tensor]:
            tokens = self.student.project(heard[pairs])
            return tokens, torch.ones(tokens.shape[:2], dtype=torch.bool, device=tokens.device)

        images = [i.image for i in inps]
        maps, rects = detect_batch(self.student, images, tokens_fn, self.batch_size, keys)
        share = elapsed_ms(start) / len(inps)
        return [PolicyOutput(rects[k], maps[k], None, None, share) for k in range(len(inps))]

    def clear_caches(self) -> None:
        """Forgets the Whisper tokens kept by waveform."""
        self._tokens.clear()

    def to(self, device: str | torch.device) -> StudentPolicy:
        """Moves the student (and, on first use, its Whisper encoder) to ``device``."""
        self.student.to(device)
        self._tokens.clear()
        return self


def load(name: str, folder: Path, card: dict[str, Any]) -> StudentPolicy:
    """The loader the registry names for the students."""
    from s2g_bench.student.policy import load_student

    return StudentPolicy(name, card, load_student(folder))
