"""``speech2grasp`` and its ablations: the student hearing the command through Whisper.

The student takes the spoken command as it is: for a sequence, the evaluator hands it the clip
of the current target's command (it cannot split a waveform at "then" the way a cascade splits
a transcript).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import torch

from s2g_bench.errors import ConfigError
from s2g_bench.policies.base import GraspPolicy, PolicyInput, PolicyOutput, elapsed_ms
from s2g_bench.policies.teacher_policies import image_batch


class StudentPolicy(GraspPolicy):
    """A shipped :class:`~s2g_bench.student.model.Student` behind the policy interface."""

    def __init__(self, name: str, card: dict[str, Any], student: Any) -> None:
        super().__init__(name, "speech", card)
        self.student = student

    @torch.no_grad()
    def act(self, inp: PolicyInput) -> PolicyOutput:
        from s2g_bench.grasp.maps import maps_to_image_rects
        from s2g_bench.speech.whisper_encoder import get_encoder

        if inp.speech is None:
            raise ConfigError(f"policy {self.name!r} listens to speech but got none")
        encoder = get_encoder(self.student.student_cfg.k_utter)
        start = time.perf_counter()
        tokens = encoder(inp.speech, inp.sample_rate)[None]  # (1, K + 1, 384)
        feats = self.student.encode_image(image_batch(self.name, inp.image))
        cls = self.student.speech_cls(feats, tokens)
        cls_ms = elapsed_ms(start)
        maps = self.student.decode(feats, cls).numpy()
        rect = maps_to_image_rects(maps, self.student.cfg)[0]
        return PolicyOutput(rect, maps[0], None, cls_ms, elapsed_ms(start))


def load(name: str, folder: Path, card: dict[str, Any]) -> StudentPolicy:
    """The loader the registry names for the students."""
    from s2g_bench.student.policy import load_student

    return StudentPolicy(name, card, load_student(folder))
