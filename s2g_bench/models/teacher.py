"""The text-conditioned grasp detector (the teacher, LGD's role).

Image path: crop the 224x224 head-camera image to the table (``crop``), a U-shaped encoder to a
bottleneck at 1/16 resolution, a decoder back to 1/2 and the grasp head. Language path: token
features (B, T, 384) with a mask (frozen MiniLM for text; any 384-wide sequence whose first
token is a summary, e.g. the speech student's), ALBEF-style fusion with the bottleneck's tokens
-> the fused [CLS] (B, 384), injected into the bottleneck by FiLM (``x * (1 + gamma) + beta``)
and a 3x3 convolution, and (``decoder_film``) again after each decoder stage: the U-Net's skips
carry every object's features past the bottleneck, so a [CLS] that only modulates the bottleneck
cannot suppress the objects it does not name. Unlike LGD's released code, the [CLS] really
reaches the image features.

With ``mask_head`` the grasp head also predicts the logit of the named object's mask, trained
against the dataset's segmentation (an auxiliary loss LGD does not have: on the val split the
target's mask covers 2.1% of the map, its quality positives 0.45%), and the quality map is gated
by it, ``quality * sigmoid(mask)``, so the top grasp stays on the object the words name.

The no-language ablation (``use_language=False``) is the same network fed the tokens of the
empty text, so its grasps cannot depend on the words.

What else was tried on this network, and why it was not adopted: ``docs/experiments/teacher.md``.

Typical use::

    model = Teacher(TeacherConfig())
    tokens, mask = model.text_tokens(["grasp the mug by its handle"])
    out = model(images, tokens, mask)       # {"maps": (B, 4, 80, 112), "cls": (B, 384)}
    rects = model.predict(images, texts)    # (B, 5) top-1 rectangles, 224-image pixels
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import torch
from torch import nn

from s2g_bench.configs import config_from_dict
from s2g_bench.errors import ConfigError
from s2g_bench.models.fusion import TOKEN_DIM, Fusion
from s2g_bench.models.heads import GraspHead
from s2g_bench.models.unet import Decoder, Encoder, conv_bn


@dataclass(frozen=True)
class TeacherConfig:
    """Architecture and pre/post-processing of the teacher.

    Attributes:
        widths: Channels of the four encoder stages (the decoder mirrors them).
        crop: ``(top, left, height, width)`` of the 224x224 image the network sees, pixels;
            both sides divisible by 16. Maps come out at half of it.
        fusion_heads: Attention heads of the fusion.
        fusion_layers: Fusion layers (ALBEF's has 6; the shipped teacher's 1).
        use_language: False for the no-language ablation.
        height_ratio: Jaw height of a predicted rectangle as a share of its opening.
        decoder_film: Also inject the [CLS] (FiLM) after each decoder stage.
        mask_head: Predict the named object's mask and gate the quality map with it.
    """

    widths: tuple[int, ...] = (16, 32, 64, 128)
    crop: tuple[int, int, int, int] = (40, 0, 160, 224)
    fusion_heads: int = 6
    fusion_layers: int = 1
    use_language: bool = True
    height_ratio: float = 0.5
    decoder_film: bool = True
    mask_head: bool = True

    def __post_init__(self) -> None:
        if self.fusion_layers < 1:
            raise ConfigError(f"fusion_layers must be >= 1, got {self.fusion_layers}")
        if self.fusion_heads < 1 or TOKEN_DIM % self.fusion_heads:
            raise ConfigError(
                f"fusion_heads must divide the token width {TOKEN_DIM}, got {self.fusion_heads}"
            )
        if len(self.widths) != 4 or min(self.widths) < 4:
            raise ConfigError(f"widths must be 4 stage widths >= 4, got {self.widths}")
        if len(self.crop) != 4 or self.crop[2] % 16 or self.crop[3] % 16:
            raise ConfigError(
                f"crop must be (top, left, height, width) with height and width divisible by "
                f"16, got {self.crop}"
            )

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> TeacherConfig:
        """The config of a card, checkpoint or recipe (lists read as tuples).

        Raises:
            ConfigError: a field this network does not have (a card of an experiment that
                left the code: ``docs/experiments/teacher.md`` names the commit to run it).
        """
        return config_from_dict(cls, d, "teacher model config")

    @property
    def cls_dim(self) -> int:
        """Width of the [CLS] the teacher injects (and the students distil)."""
        return TOKEN_DIM

    @property
    def map_scale(self) -> float:
        """Map pixels per image pixel."""
        return 0.5


class Teacher(nn.Module):
    """See the module docstring. Inputs: images (B, 3, 224, 224) uint8 or float in [0, 1].

    The network may sit on any device (``model.to("cuda")``); images and text tokens may come
    from the CPU: :meth:`preprocess` moves the crop and :meth:`text_tokens` the tokens to the
    model's device (a no-op on the CPU), and outputs stay on the device.
    """

    def __init__(self, cfg: TeacherConfig | None = None) -> None:
        super().__init__()
        self.cfg = cfg = cfg or TeacherConfig()
        # Creation order fixes the initial weights (and so a seed's run): keep it.
        self.encoder = Encoder(3, cfg.widths)
        self.fusion = Fusion(cfg.widths[-1], TOKEN_DIM, cfg.fusion_heads, cfg.fusion_layers)
        c = cfg.widths[-1]
        self.film = _identity_film(c)
        self.inject = conv_bn(c, c)
        self.decoder = Decoder(cfg.widths)
        stage_widths = cfg.widths[1:-1][::-1] if cfg.decoder_film else ()
        self.decoder_film = nn.ModuleList(_identity_film(w) for w in stage_widths)
        self.head = GraspHead(cfg.widths[1], 5 if cfg.mask_head else 4)

    # --- pieces -------------------------------------------------------------------------------
    def preprocess(self, images: torch.Tensor) -> torch.Tensor:
        """(B, 3, 224, 224) uint8 or [0, 1] float -> the cropped, centred float (B, 3, h, w)."""
        if images.ndim != 4 or images.shape[1] != 3:
            raise ConfigError(
                f"the teacher reads (B, 3, H, W) RGB images, got {tuple(images.shape)}"
            )
        top, left, h, w = self.cfg.crop
        x = images[..., top : top + h, left : left + w].to(self.device)
        x = x.float() / 255.0 if x.dtype == torch.uint8 else x.float()
        return x - 0.5

    @property
    def device(self) -> torch.device:
        """Where the network's weights are."""
        return self.head.out.weight.device

    def text_tokens(
        self, texts: Sequence[str], batched: bool = False
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Frozen MiniLM token features (B, T, 384) and mask (B, T) on the model's device; the
        empty text's for every text without language. ``batched``: the batched policies' path
        (:meth:`~s2g_bench.models.text_encoder.TextEncoder.tokens`)."""
        from s2g_bench.models.text_encoder import shared_text_encoder

        texts = list(texts) if self.cfg.use_language else [""] * len(texts)
        tokens, mask = shared_text_encoder().tokens(texts, batched=batched)
        return tokens.to(self.device), mask.to(self.device)

    def encode_image(self, images: torch.Tensor) -> list[torch.Tensor]:
        """Encoder features [H/2, H/4, H/8, H/16] of the preprocessed crop."""
        return self.encoder(self.preprocess(images))

    def encode_cls(
        self, feats: list[torch.Tensor], tokens: torch.Tensor, mask: torch.Tensor
    ) -> torch.Tensor:
        """Fused [CLS] (B, 384) of a token sequence (B, T, 384) with mask (B, T) and the
        image's bottleneck ``feats[3]``."""
        return self.fusion(tokens, mask, feats[3])

    def image_memory(self, feats: list[torch.Tensor]) -> list[tuple[torch.Tensor, torch.Tensor]]:
        """The fusion's per-layer keys and values of the bottleneck ``feats[3]``
        (:meth:`Fusion.image_memory`): computed once per image, shared by its commands."""
        return self.fusion.image_memory(feats[3])

    def cls_from_memory(
        self,
        tokens: torch.Tensor,
        mask: torch.Tensor,
        memory: list[tuple[torch.Tensor, torch.Tensor]],
    ) -> torch.Tensor:
        """:meth:`encode_cls` from an :meth:`image_memory` (rows gathered per token sequence),
        equal to float rounding."""
        return self.fusion.cls_from_memory(tokens, mask, memory)

    def text_query(self, tokens: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """(B, 384) the fusion's image-free [CLS] query (:meth:`Fusion.query`) of a token
        sequence (B, T, 384) with mask (B, T)."""
        return self.fusion.query(tokens, mask)

    @torch.no_grad()
    def encode_text(self, images: torch.Tensor, texts: Sequence[str]) -> torch.Tensor:
        """The fused [CLS] (B, 384) of one text per image: what the students distil."""
        tokens, mask = self.text_tokens(texts)
        return self.encode_cls(self.encode_image(images), tokens, mask)

    def decode(self, feats: list[torch.Tensor], cls: torch.Tensor) -> torch.Tensor:
        """Maps (B, 4, h/2, w/2) from encoder features and a [CLS] injected at the bottleneck.

        ``feats`` and ``cls`` must have the same batch; :meth:`forward` repeats a scene's
        features for each of its instructions (``image_index``). With ``mask_head`` the
        quality map comes gated by the target mask.
        """
        return self.decode_with_mask(feats, cls)[0]

    def decode_with_mask(
        self, feats: list[torch.Tensor], cls: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor | None]:
        """:meth:`decode`'s maps and the target-mask logits (B, h/2, w/2) (None without
        ``mask_head``)."""
        bottleneck = self.inject(_film(self.film, feats[-1], cls))
        films = [lambda x, f=f: _film(f, x, cls) for f in self.decoder_film]
        maps = self.head(self.decoder(bottleneck, feats[:-1], films or None))  # (B, 4|5, h/4, w/4)
        maps = nn.functional.interpolate(
            maps, scale_factor=2.0, mode="bilinear", align_corners=False
        )
        if not self.cfg.mask_head:
            return maps, None
        logits = maps[:, 4]
        gated = maps[:, 0] * torch.sigmoid(logits)
        return torch.cat([gated[:, None], maps[:, 1:4]], dim=1), logits

    # --- whole model --------------------------------------------------------------------------
    def forward(
        self,
        images: torch.Tensor,
        tokens: torch.Tensor | None = None,
        mask: torch.Tensor | None = None,
        cls: torch.Tensor | None = None,
        image_index: torch.Tensor | None = None,
    ) -> dict[str, torch.Tensor]:
        """Maps from images and either a token sequence (with mask) or a given [CLS].

        Args:
            images: (S, 3, 224, 224) uint8 or [0, 1] float.
            tokens: (B, T, 384) token features; ``mask`` (B, T) bool, True on real tokens.
            cls: (B, 384) a [CLS] to use instead of fusing ``tokens``.
            image_index: (B,) long, which image each instruction is about (several
                instructions per scene share one pass of the encoder); None when B == S.

        Returns:
            ``{"maps": (B, 4, h, w), "cls": (B, 384)}`` with (h, w) half the crop's size; with
            ``mask_head`` also ``"mask"``: (B, h, w) target-mask logits.
        """
        feats = self.encode_image(images)
        if image_index is not None:
            feats = [f[image_index.to(f.device)] for f in feats]
        if cls is None:
            if tokens is None or mask is None:
                raise ConfigError("pass tokens and mask, or cls")
            cls = self.encode_cls(feats, tokens, mask)
        maps, target_mask = self.decode_with_mask(feats, cls)
        out = {"maps": maps, "cls": cls}
        if target_mask is not None:
            out["mask"] = target_mask
        return out

    @torch.no_grad()
    def predict(self, images: torch.Tensor, texts: Sequence[str]) -> np.ndarray:
        """Top-1 rectangles (B, 5) ``[cx, cy, angle, width, height]`` in 224-image pixels."""
        from s2g_bench.grasp.maps import maps_to_image_rects

        tokens, mask = self.text_tokens(texts)
        maps = self(images, tokens, mask)["maps"]
        return maps_to_image_rects(maps.cpu().numpy(), self.cfg)


def _identity_film(channels: int) -> nn.Linear:
    """A FiLM linear (384 -> 2 * channels) that starts at the identity (gamma = beta = 0)."""
    film = nn.Linear(TOKEN_DIM, 2 * channels)
    nn.init.zeros_(film.weight)
    nn.init.zeros_(film.bias)
    return film


def _film(linear: nn.Linear, x: torch.Tensor, cls: torch.Tensor) -> torch.Tensor:
    """``x * (1 + gamma) + beta`` with (gamma, beta) = linear(cls); x (B, C, h, w), cls (B, 384)."""
    gamma, beta = linear(cls)[:, :, None, None].chunk(2, dim=1)
    return x * (1 + gamma) + beta
