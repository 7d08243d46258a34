"""The Speech2Grasp student: the teacher's network hearing Whisper tokens through a projector.

Speech path: frozen Whisper tiny.en -> [SUMMARY] + K [UTTER] tokens (B, K + 1, 384) (see
:mod:`s2g_bench.speech.whisper_encoder`) -> :class:`Projector` (two token-mixing self-attention
blocks, then an MLP with a skip; the paper has the MLP only, ``projector_mixing=0``) -> the
teacher's fusion in place of the MiniLM text tokens -> the student's [CLS], injected as the
teacher injects its own. Image path (``use_dwt``): the crop's Haar LL, LH and HL subbands (9
channels at half resolution, HH discarded), after parameter-free wavelet shrinkage whose noise
level comes from HH (:func:`~s2g_bench.student.dwt.denoised_subbands`; exactly the identity on
clean renders), into a stride-1 first convolution initialised to match the teacher's stride-2
RGB one (:func:`~s2g_bench.student.dwt.stem_from_rgb`).

Trained: the projector and the first ``trained_stages`` encoder stages. Frozen: the rest of the
encoder, the fusion, the FiLM injections, the decoder and the grasp head (the paper keeps the
head frozen and fine-tunes only the first layers, to keep the teacher's grasp skill).

Typical use::

    student = Student.from_teacher(load_teacher("teacher"), StudentConfig())
    tokens = speech_tokens([wave])                 # (1, 9, 384)
    out = student.forward_speech(images, tokens)   # {"maps": (1, 4, 80, 112), "cls": (1, 384)}
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import cast

import numpy as np
import torch
from torch import nn

from s2g_bench.configs import config_from_dict
from s2g_bench.errors import ConfigError
from s2g_bench.models.fusion import TOKEN_DIM
from s2g_bench.models.teacher import Teacher, TeacherConfig
from s2g_bench.student.dwt import KEPT, denoised_subbands, stem_from_rgb


@dataclass(frozen=True)
class StudentConfig:
    """What the student changes in the teacher.

    Attributes:
        use_dwt: Feed the LL, LH, HL subbands instead of RGB (False: the no-DWT ablation).
        k_utter: [UTTER] tokens after the [SUMMARY] token.
        projector_hidden: Hidden width of the projector's MLP.
        trained_stages: Encoder stages trained (1: the first convolution; 2: and the next stage).
        shrink_threshold: Wavelet shrinkage of the subbands, in units of the HH noise level
            (0: off, the paper's plain LL, LH, HL); see :mod:`~s2g_bench.student.dwt`.
        shrink_ll_levels: Further Haar levels through which LL is denoised.
        projector_mixing: Self-attention blocks over the K + 1 tokens before the projector's
            MLP (0: the paper's per-token MLP; see :class:`Projector`).
    """

    use_dwt: bool = True
    k_utter: int = 8
    projector_hidden: int = 768
    projector_mixing: int = 2
    trained_stages: int = 2
    shrink_threshold: float = 3.0
    shrink_ll_levels: int = 2

    def __post_init__(self) -> None:
        if not 0 <= self.trained_stages <= 4:
            raise ConfigError(f"trained_stages must be 0-4, got {self.trained_stages}")
        if self.k_utter < 1 or self.projector_hidden < 1:
            raise ConfigError("k_utter and projector_hidden must be >= 1")
        if self.shrink_threshold < 0 or self.shrink_ll_levels < 0:
            raise ConfigError("shrink_threshold and shrink_ll_levels must be >= 0")
        if self.projector_mixing < 0:
            raise ConfigError(f"projector_mixing must be >= 0, got {self.projector_mixing}")

    def to_json(self) -> dict:
        return asdict(self)

    @classmethod
    def from_json(cls, d: dict) -> StudentConfig:
        """A card's, checkpoint's or recipe's config.

        Raises:
            ConfigError: a field the student does not have.
        """
        return config_from_dict(cls, d, "student model config")


class TokenMixer(nn.Module):
    """One pre-norm self-attention block over the token sequence, (B, T, 384) both.

    Per-token maps cannot move a name heard in one [UTTER] segment to where the fusion expects
    it; attention can. Positions are learned (pooled tokens carry no order of their own); the
    output projection starts at zero, so an untrained mixer is exactly the identity.
    """

    def __init__(self, dim: int, tokens: int, heads: int = 6) -> None:
        super().__init__()
        self.positions = nn.Parameter(torch.zeros(tokens, dim))
        self.norm = nn.LayerNorm(dim)
        self.attention = nn.MultiheadAttention(dim, heads, batch_first=True)
        nn.init.zeros_(self.attention.out_proj.weight)
        nn.init.zeros_(self.attention.out_proj.bias)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if x.shape[1] > self.positions.shape[0]:
            raise ConfigError(
                f"the mixer was built for {self.positions.shape[0]} tokens, got {x.shape[1]}"
            )
        h = self.norm(x + self.positions[: x.shape[1]])
        return x + self.attention(h, h, h, need_weights=False)[0]


class Projector(nn.Module):
    """Whisper tokens -> pseudo-text tokens: ``x + MLP(LayerNorm(x))``, (B, T, 384) both.

    The skip keeps the projection near the identity (the paper adds it against overfitting);
    the last layer starts at zero, so the untrained projector is exactly the identity. With
    ``mixing`` > 0, that many :class:`TokenMixer` blocks run first (a deviation from the
    paper's per-token MLP; the shipped students use one).
    """

    def __init__(
        self, dim: int = TOKEN_DIM, hidden: int = 768, mixing: int = 0, tokens: int = 9
    ) -> None:
        super().__init__()
        self.mixers = nn.ModuleList(TokenMixer(dim, tokens) for _ in range(mixing))
        self.norm = nn.LayerNorm(dim)
        self.mlp = nn.Sequential(nn.Linear(dim, hidden), nn.GELU(), nn.Linear(hidden, dim))
        last = cast(nn.Linear, self.mlp[-1])  # Sequential items are typed as Module
        nn.init.zeros_(last.weight)
        nn.init.zeros_(last.bias)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for mixer in self.mixers:
            x = mixer(x)
        return x + self.mlp(self.norm(x))


class Student(Teacher):
    """See the module docstring. Build it with :meth:`from_teacher` (or load a shipped one)."""

    def __init__(self, teacher_cfg: TeacherConfig, cfg: StudentConfig | None = None) -> None:
        super().__init__(teacher_cfg)
        self.student_cfg = cfg = cfg or StudentConfig()
        if cfg.use_dwt:
            first = cast(nn.Sequential, self.encoder.stages[0])  # conv_bn: Conv2d, BN, ReLU
            stem = cast(nn.Conv2d, first[0])
            first[0] = nn.Conv2d(3 * len(KEPT), stem.out_channels, 3, 1, 1, bias=False)
        self.projector = Projector(
            TOKEN_DIM, cfg.projector_hidden, cfg.projector_mixing, cfg.k_utter + 1
        )
        for p in self.parameters():
            p.requires_grad_(False)
        for module in self.trained_modules():
            for p in module.parameters():
                p.requires_grad_(True)

    @classmethod
    def from_teacher(cls, teacher: Teacher, cfg: StudentConfig | None = None) -> Student:
        """A student initialised from ``teacher``: same weights, the stem converted for DWT."""
        cfg = cfg or StudentConfig()
        student = cls(teacher.cfg, cfg)
        state = {k: v.clone() for k, v in teacher.state_dict().items()}
        if cfg.use_dwt:
            stem_key = "encoder.stages.0.0.weight"
            state[stem_key] = stem_from_rgb(state[stem_key])
        missing, unexpected = student.load_state_dict(state, strict=False)
        if unexpected or any(not k.startswith("projector.") for k in missing):
            raise ConfigError(f"teacher weights do not fit the student: {missing} {unexpected}")
        return student

    # --- what is trained --------------------------------------------------------------------
    def trained_modules(self) -> list[nn.Module]:
        """The projector and the first ``trained_stages`` encoder stages."""
        n = self.student_cfg.trained_stages
        return [self.projector, *self.encoder.stages[:n]]

    def trained_state(self) -> dict[str, torch.Tensor]:
        """Weights and buffers of :meth:`trained_modules` (what a shipped student stores)."""
        prefixes = ("projector.",) + tuple(
            f"encoder.stages.{i}." for i in range(self.student_cfg.trained_stages)
        )
        return {k: v for k, v in self.state_dict().items() if k.startswith(prefixes)}

    def train(self, mode: bool = True) -> Student:
        """Frozen modules stay in eval mode (their batch-norm statistics are the teacher's)."""
        super().train(False)
        if mode:
            for module in self.trained_modules():
                module.train(True)
        self.training = mode
        return self

    # --- image and speech paths -------------------------------------------------------------
    def preprocess(self, images: torch.Tensor) -> torch.Tensor:
        """(B, 3, 224, 224) -> the centred crop (B, 3, h, w), or its subbands (B, 9, h/2, w/2)."""
        x = super().preprocess(images)
        cfg = self.student_cfg
        if not cfg.use_dwt:
            return x
        return denoised_subbands(x, cfg.shrink_threshold, cfg.shrink_ll_levels)

    def project(self, speech: torch.Tensor, use_projector: bool = True) -> torch.Tensor:
        """(B, K + 1, 384) Whisper tokens (on any device) -> pseudo-text tokens on the model's
        device (raw ones without projector)."""
        if speech.ndim != 3 or speech.shape[-1] != TOKEN_DIM:
            raise ConfigError(
                f"speech tokens must be (B, T, {TOKEN_DIM}), got {tuple(speech.shape)}"
            )
        speech = speech.to(self.device)
        return self.projector(speech) if use_projector else speech

    def speech_cls(
        self, feats: list[torch.Tensor], speech: torch.Tensor, use_projector: bool = True
    ) -> torch.Tensor:
        """The student's [CLS] (B, ``cls_dim``) from encoder features and Whisper tokens."""
        tokens = self.project(speech, use_projector)
        mask = torch.ones(tokens.shape[:2], dtype=torch.bool, device=tokens.device)
        return self.encode_cls(feats, tokens, mask)

    def speech_query(self, speech: torch.Tensor) -> torch.Tensor:
        """(B, ``cls_dim``) the image-free [CLS] query (:meth:`Teacher.text_query`) of Whisper
        tokens."""
        tokens = self.project(speech)
        mask = torch.ones(tokens.shape[:2], dtype=torch.bool, device=tokens.device)
        return self.text_query(tokens, mask)

    def speech_cls_and_query(
        self, feats: list[torch.Tensor], speech: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """:meth:`speech_cls` and :meth:`speech_query` (both (B, ``cls_dim``)) from one
        projection."""
        tokens = self.project(speech)
        mask = torch.ones(tokens.shape[:2], dtype=torch.bool, device=tokens.device)
        return self.encode_cls(feats, tokens, mask), self.text_query(tokens, mask)

    def forward_speech(
        self,
        images: torch.Tensor,
        speech: torch.Tensor,
        image_index: torch.Tensor | None = None,
        use_projector: bool = True,
    ) -> dict[str, torch.Tensor]:
        """Maps and [CLS] from images (S, 3, 224, 224) and Whisper tokens (B, K + 1, 384)."""
        feats = self.encode_image(images)
        if image_index is not None:
            feats = [f[image_index.to(f.device)] for f in feats]
        cls = self.speech_cls(feats, speech, use_projector)
        return {"maps": self.decode(feats, cls), "cls": cls}

    @torch.no_grad()
    def predict_speech(self, images: torch.Tensor, speech: torch.Tensor) -> np.ndarray:
        """Top-1 rectangles (B, 5) ``[cx, cy, angle, width, height]`` in 224-image pixels."""
        from s2g_bench.grasp.maps import maps_to_image_rects

        maps = self.forward_speech(images, speech)["maps"]
        return maps_to_image_rects(maps.cpu().numpy(), self.cfg)


def speech_tokens(
    clips: list[np.ndarray], k_utter: int = 8, device: str | torch.device = "cpu"
) -> torch.Tensor:
    """(B, k_utter + 1, 384) Whisper tokens of 16 kHz clips (each at its own length + 1 s), by
    the encoder on ``device`` (the tokens stay there)."""
    from s2g_bench.speech.whisper_encoder import get_encoder

    return get_encoder(k_utter, device=str(device)).encode_batch(clips)
