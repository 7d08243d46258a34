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

With ``depth`` (opt-in; LGD reads RGB alone) the network also reads the head camera's depth as a
fourth channel, as GR-ConvNet reads RGB-D: each row's depth minus that row's median (the table,
since objects cover a few percent of a row), so the channel holds the objects' relief whatever
the camera's tilt (:func:`depth_relief`). No camera-noise model covers depth, so these teachers
are scored on clean images.

With ``two_stream`` (opt-in) a second image path reads the RGB channels alone (beside an RGB-D
path with ``depth``, else beside the first RGB path, from its own initial weights): one fusion
attends to both paths' bottleneck tokens (their channels side by side) and gives the one [CLS],
which each path injects into its own decoder; each path has its own grasp head, trained on its
own maps (``"path_maps"``), and the teacher's maps are their mean. Averaging the maps of a
separately trained RGB and RGB-D teacher lifted test H (the experiment log); this is that pair
as one network with one [CLS] for the students to distil (it scored below the pair: experiment
log). With ``fusion_per_path`` (opt-in; needs ``two_stream``) each path has its own fusion over
its own bottleneck, and the teacher's [CLS] (B, 768) is the two fusions' [CLS] side by side,
each path injecting its own half: two readings of a name, trained as one network (an ensemble of
two detectors that share only their batches; two RGB paths scored test H 0.499 and 0.432 with
two seeds: experiment log).

With ``sentence_query`` (opt-in) the fusion's first token, ALBEF's [CLS] query, is MiniLM's
sentence embedding (the mean of its token features, the pooling all-MiniLM-L6-v2 was trained
with) in place of BERT's [CLS] token, which that training never used, so that an unseen
object's name would start the query near the seen names MiniLM finds alike (it scored worse on
the test split: experiment log).

With ``mask_similarity`` (opt-in; needs ``mask_head``) the target mask's logits are not a head
channel but the scaled cosine between a pixel embedding of the encoder's features, which no text
reaches, and a projection of the [CLS] (:class:`MaskSimilarity`), as LSeg scores pixels against
a label's embedding: the words choose pixels through one dot product (the experiment log).

With ``fusion_ensemble`` K > 1 (opt-in; one image path) there are K fusions, each from its own
initial weights, and the one [CLS] (B, 384) is the mean of theirs. What a network makes of a
name it never learnt is set largely by its initial weights (two seeds of one recipe differ by
0.07 to 0.10 in U: experiment log), and the mean of K readings was meant to vary less while the
students still distil one [CLS]. Trained only through their mean, four fusions split one code
between them instead (members' [CLS] near orthogonal) and scored test H 0.435: experiment log.

The opt-in variants' figures are in the teacher's experiment log,
``benchmarks/TEACHER-EXPERIMENTS.md``.

Typical use::

    model = Teacher(TeacherConfig())
    tokens, mask = model.text_tokens(["grasp the mug by its handle"])
    out = model(images, tokens, mask)       # {"maps": (B, 4, 80, 112), "cls": (B, 384)}
    rects = model.predict(images, texts)    # (B, 5) top-1 rectangles, 224-image pixels
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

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
        fusion_layers: Fusion layers. The teacher's own fusion is built with one and the others
            are appended after every other module, so the rest of the network starts from the
            one-layer teacher's initial weights.
        use_language: False for the no-language ablation.
        height_ratio: Jaw height of a predicted rectangle as a share of its opening.
        decoder_film: Also inject the [CLS] (FiLM) after each decoder stage.
        mask_head: Predict the named object's mask and gate the quality map with it.
        depth: Read depth too: images are (B, 4, 224, 224) float, RGB in [0, 1] and depth in
            metres (:func:`depth_relief`).
        two_stream: Add an RGB-only image path beside the first (RGB-D with ``depth``),
            sharing the fusion and [CLS]; the maps are the two paths' mean.
        sentence_query: The text's first token is MiniLM's mean-pooled sentence embedding.
        fusion_per_path: Each image path its own fusion; the [CLS] is theirs side by side
            (``cls_dim`` 768). Needs ``two_stream``.
        mask_similarity: The target mask's logits are the scaled cosine between a pixel
            embedding of the encoder's features (no text reaches them) and a projection of the
            [CLS], as LSeg scores pixels against a label's embedding, in place of the grasp
            head's fifth channel. Needs ``mask_head``; one image path.
        decode_at_half: The decoder's last stage (with the stem's skip) and the grasp head run
            at the maps' own resolution, half the crop's, instead of a quarter upsampled
            twofold (GR-ConvNet and LGD predict at the input's).
        fusion_ensemble: Fusions, each from its own initial weights, whose [CLS] (and
            image-free queries) are averaged into the one [CLS]; one image path.
    """

    widths: tuple[int, ...] = (16, 32, 64, 128)
    crop: tuple[int, int, int, int] = (40, 0, 160, 224)
    fusion_heads: int = 6
    fusion_layers: int = 1
    use_language: bool = True
    height_ratio: float = 0.5
    decoder_film: bool = True
    mask_head: bool = False
    depth: bool = False
    two_stream: bool = False
    sentence_query: bool = False
    fusion_per_path: bool = False
    mask_similarity: bool = False
    decode_at_half: bool = False
    fusion_ensemble: int = 1

    def __post_init__(self) -> None:
        if self.fusion_ensemble < 1 or (self.fusion_ensemble > 1 and self.two_stream):
            raise ConfigError(
                "fusion_ensemble must be >= 1, and above 1 needs one image path, got "
                f"{self.fusion_ensemble} with two_stream={self.two_stream}"
            )
        if self.mask_similarity and (not self.mask_head or self.two_stream):
            raise ConfigError(
                "mask_similarity replaces the mask head's logits: it needs "
                "mask_head and one image path"
            )
        if self.fusion_per_path and not self.two_stream:
            raise ConfigError("fusion_per_path gives each image path a fusion: it needs two_stream")
        if self.fusion_layers < 1:
            raise ConfigError(f"fusion_layers must be >= 1, got {self.fusion_layers}")
        if len(self.widths) != 4 or min(self.widths) < 4:
            raise ConfigError(f"widths must be 4 stage widths >= 4, got {self.widths}")
        if self.crop[2] % 16 or self.crop[3] % 16:
            raise ConfigError(f"crop height and width must be divisible by 16, got {self.crop}")

    def to_json(self) -> dict:
        return asdict(self)

    @classmethod
    def from_json(cls, d: dict) -> TeacherConfig:
        old = {"decoder_film": False, "mask_head": False, "depth": False}
        new = {
            "two_stream": False,
            "sentence_query": False,
            "fusion_per_path": False,
            "mask_similarity": False,
            "decode_at_half": False,
            "fusion_ensemble": 1,
        }
        d = {**old, **new, **d}  # older cards
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})

    @property
    def cls_dim(self) -> int:
        """Width of the [CLS] the teacher injects (and the students distil)."""
        return 2 * TOKEN_DIM if self.fusion_per_path else TOKEN_DIM

    @property
    def map_scale(self) -> float:
        """Map pixels per image pixel."""
        return 0.5


class Teacher(nn.Module):
    """See the module docstring. Inputs: images (B, 3, 224, 224) uint8 or float in [0, 1]."""

    def __init__(self, cfg: TeacherConfig | None = None) -> None:
        super().__init__()
        self.cfg = cfg = cfg or TeacherConfig()
        # Creation order fixes the initial weights: kept as the single-path teacher had it.
        self.encoder = Encoder(self.in_channels, cfg.widths)
        paths = 2 if cfg.two_stream and not cfg.fusion_per_path else 1
        self.fusion = Fusion(paths * cfg.widths[-1], TOKEN_DIM, cfg.fusion_heads, 1)
        self.film, self.inject, self.decoder, self.decoder_film, self.head = _decoding(cfg)
        if cfg.two_stream:
            self.rgb_path = ImagePath(cfg, 3)
        if cfg.mask_similarity:
            self.similarity = MaskSimilarity(cfg.widths, TOKEN_DIM)
        if cfg.fusion_ensemble > 1:  # created last, so the other weights start as without them
            self.more_fusions = nn.ModuleList(
                Fusion(cfg.widths[-1], TOKEN_DIM, cfg.fusion_heads, cfg.fusion_layers)
                for _ in range(cfg.fusion_ensemble - 1)
            )
        for _ in range(cfg.fusion_layers - 1):  # last too, for the same reason
            self.fusion.add_layer()

    # --- pieces -------------------------------------------------------------------------------
    @property
    def in_channels(self) -> int:
        """Channels of the images the network reads: 3 (RGB), 4 with ``depth``."""
        return 4 if self.cfg.depth else 3

    def preprocess(self, images: torch.Tensor) -> torch.Tensor:
        """(B, 3, 224, 224) uint8 or [0, 1] float -> cropped, centred float (B, 3, h, w); with
        ``depth``, (B, 4, 224, 224) float (depth in metres) -> (B, 4, h, w), the relief last."""
        if images.ndim != 4 or images.shape[1] != self.in_channels:
            raise ConfigError(
                f"this teacher reads (B, {self.in_channels}, H, W) images"
                + (" (RGB and depth in metres)" if self.cfg.depth else " (RGB)")
                + f", got {tuple(images.shape)}"
            )
        top, left, h, w = self.cfg.crop
        x = images[..., top : top + h, left : left + w]
        if self.cfg.depth:
            if x.dtype == torch.uint8:
                raise ConfigError("RGB-D images must be float: RGB in [0, 1], depth in metres")
            return torch.cat([x[:, :3].float() - 0.5, depth_relief(x[:, 3:].float())], dim=1)
        x = x.float() / 255.0 if x.dtype == torch.uint8 else x.float()
        return x - 0.5

    def text_tokens(self, texts: Sequence[str]) -> tuple[torch.Tensor, torch.Tensor]:
        """Frozen MiniLM token features (B, T, 384) and mask; the empty text without language;
        with ``sentence_query``, the first token replaced by the mean over the real tokens."""
        from s2g_bench.models.text_encoder import mean_pool, shared_text_encoder

        texts = list(texts) if self.cfg.use_language else [""] * len(texts)
        tokens, mask = shared_text_encoder().tokens(texts)
        if self.cfg.sentence_query:
            tokens = torch.cat([mean_pool(tokens, mask)[:, None], tokens[:, 1:]], dim=1)
        return tokens, mask

    @property
    def paths(self) -> list[nn.Module]:
        """The image paths: this module's own, and with ``two_stream`` the RGB one."""
        return [self, self.rgb_path] if self.cfg.two_stream else [self]

    @property
    def fusions(self) -> list[nn.Module]:
        """The fusions: one, with ``fusion_per_path`` each path's (their [CLS] side by side),
        with ``fusion_ensemble`` K the K whose [CLS] are averaged."""
        if self.cfg.fusion_per_path:
            return [p.fusion for p in self.paths]
        return [self.fusion, *getattr(self, "more_fusions", ())]

    def encode_image(self, images: torch.Tensor) -> list[torch.Tensor]:
        """Encoder features [H/2, H/4, H/8, H/16] of the preprocessed crop; with
        ``two_stream``, the first path's four (RGB-D with ``depth``) then the RGB path's four."""
        x = self.preprocess(images)
        feats = self.encoder(x)
        if self.cfg.two_stream:  # the second path reads RGB: all of x, or x without depth
            feats = feats + self.rgb_path.encoder(x[:, :3] if self.cfg.depth else x)
        return feats

    def encode_cls(
        self, feats: list[torch.Tensor], tokens: torch.Tensor, mask: torch.Tensor
    ) -> torch.Tensor:
        """Fused [CLS] (B, 384) of a token sequence (B, T, 384) with mask (B, T) and the image
        (every path's bottleneck, channels side by side); with ``fusion_per_path``, (B, 768):
        each path's fusion over its own bottleneck, side by side."""
        bottlenecks = feats[3::4]
        if self.cfg.fusion_per_path:
            pairs = zip(self.fusions, bottlenecks, strict=True)
            return torch.cat([f(tokens, mask, b) for f, b in pairs], dim=1)
        image = bottlenecks[0] if len(bottlenecks) == 1 else torch.cat(bottlenecks, dim=1)
        if self.cfg.fusion_ensemble > 1:
            return torch.stack([f(tokens, mask, image) for f in self.fusions]).mean(0)
        return self.fusion(tokens, mask, image)

    def text_query(self, tokens: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """(B, ``cls_dim``) the fusion's image-free [CLS] query (:meth:`Fusion.query`) of a token
        sequence (B, T, 384) with mask (B, T); with ``fusion_per_path``, each fusion's, side by
        side; with ``fusion_ensemble``, their mean."""
        queries = [f.query(tokens, mask) for f in self.fusions]
        if self.cfg.fusion_ensemble > 1:
            return torch.stack(queries).mean(0)
        return torch.cat(queries, dim=1)

    @torch.no_grad()
    def encode_text(self, images: torch.Tensor, texts: Sequence[str]) -> torch.Tensor:
        """The fused [CLS] (B, ``cls_dim``) of one text per image: what the students distil."""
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
        ``mask_head``); with ``two_stream``, the paths' means."""
        return _path_mean(self.decode_paths(feats, cls))

    def decode_paths(
        self, feats: list[torch.Tensor], cls: torch.Tensor
    ) -> list[tuple[torch.Tensor, torch.Tensor | None]]:
        """Each image path's (maps, target-mask logits), as :meth:`decode_with_mask`; with
        ``fusion_per_path`` each path injects its own 384 channels of ``cls``."""
        per_path = self.cfg.fusion_per_path
        return [
            _decode(
                path,
                feats[4 * i : 4 * i + 4],
                cls[:, TOKEN_DIM * i : TOKEN_DIM * (i + 1)] if per_path else cls,
                self.cfg.mask_head,
                getattr(path, "similarity", None),
            )
            for i, path in enumerate(self.paths)
        ]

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
            cls: (B, ``cfg.cls_dim``) a [CLS] to use instead of fusing ``tokens``.
            image_index: (B,) long, which image each instruction is about (several
                instructions per scene share one pass of the encoder); None when B == S.

        Returns:
            ``{"maps": (B, 4, h, w), "cls": (B, cls_dim)}`` with (h, w) half the crop's size; with
            ``mask_head`` ``"mask"``: (B, h, w) target-mask logits; with ``two_stream``
            ``"path_maps"`` and ``"path_masks"``: each path's, whose means those are.
        """
        feats = self.encode_image(images)
        if image_index is not None:
            feats = [f[image_index] for f in feats]
        if cls is None:
            if tokens is None or mask is None:
                raise ConfigError("pass tokens and mask, or cls")
            cls = self.encode_cls(feats, tokens, mask)
        outs = self.decode_paths(feats, cls)
        maps, target_mask = _path_mean(outs)
        out = {"maps": maps, "cls": cls}
        if target_mask is not None:
            out["mask"] = target_mask
        if len(outs) > 1:
            out["path_maps"] = [m for m, _ in outs]
            if target_mask is not None:
                out["path_masks"] = [k for _, k in outs]
        return out

    @torch.no_grad()
    def predict(self, images: torch.Tensor, texts: Sequence[str]) -> np.ndarray:
        """Top-1 rectangles (B, 5) ``[cx, cy, angle, width, height]`` in 224-image pixels."""
        from s2g_bench.grasp.maps import maps_to_image_rects

        tokens, mask = self.text_tokens(texts)
        maps = self(images, tokens, mask)["maps"]
        return maps_to_image_rects(maps.cpu().numpy(), self.cfg)


class ImagePath(nn.Module):
    """A second image path of a ``two_stream`` teacher: its own encoder (``in_channels``
    input channels), [CLS] injection, decoder and grasp head; the fusion is the teacher's, or
    with ``fusion_per_path`` its own."""

    def __init__(self, cfg: TeacherConfig, in_channels: int) -> None:
        super().__init__()
        self.encoder = Encoder(in_channels, cfg.widths)
        self.film, self.inject, self.decoder, self.decoder_film, self.head = _decoding(cfg)
        if cfg.fusion_per_path:
            self.fusion = Fusion(cfg.widths[-1], TOKEN_DIM, cfg.fusion_heads, cfg.fusion_layers)


def _decoding(cfg: TeacherConfig) -> tuple[nn.Module, ...]:
    """An image path's modules after its encoder: the bottleneck FiLM and its 3x3 convolution,
    the decoder, the decoder stages' FiLMs and the grasp head (FiLMs start at the identity)."""
    c = cfg.widths[-1]
    film = nn.Linear(TOKEN_DIM, 2 * c)
    nn.init.zeros_(film.weight)
    nn.init.zeros_(film.bias)
    inject = conv_bn(c, c)
    decoder = Decoder(cfg.widths, to_half=cfg.decode_at_half)
    first = 0 if cfg.decode_at_half else 1
    stage_widths = cfg.widths[first:-1][::-1] if cfg.decoder_film else ()
    decoder_film = nn.ModuleList(nn.Linear(TOKEN_DIM, 2 * w) for w in stage_widths)
    for stage_film in decoder_film:
        nn.init.zeros_(stage_film.weight)
        nn.init.zeros_(stage_film.bias)
    head = GraspHead(cfg.widths[first], 5 if cfg.mask_head and not cfg.mask_similarity else 4)
    return film, inject, decoder, decoder_film, head


class MaskSimilarity(nn.Module):
    """Target-mask logits as the scaled cosine between each pixel's embedding and the [CLS]'s
    (``mask_similarity``): the words choose pixels only through one dot product with image
    features they never modulated (it scored worse on unseen names than the head: experiment
    log).

    Args:
        widths: The encoder's four stage widths; the last two are embedded at 1/8.
        cls_dim: Width of the [CLS].
        dim: Embedding width.
    """

    def __init__(self, widths: tuple[int, ...], cls_dim: int, dim: int = 64) -> None:
        super().__init__()
        # 1x1 at 1/8: a 3x3 at 1/4 over three stages more than doubled a training step's time.
        self.pixel = nn.Sequential(conv_bn(sum(widths[2:]), dim, k=1), nn.Conv2d(dim, dim, 1))
        self.text = nn.Linear(cls_dim, dim)
        self.log_scale = nn.Parameter(torch.tensor(float(np.log(10.0))))
        self.bias = nn.Parameter(torch.zeros(()))

    def forward(self, feats: list[torch.Tensor], cls: torch.Tensor) -> torch.Tensor:
        """(B, h/4, w/4) logits from encoder features [H/2, H/4, H/8, H/16] and cls (B, D),
        scored at 1/8 and upsampled."""
        stack = [feats[2], F.interpolate(feats[3], size=feats[2].shape[-2:], mode="nearest")]
        pixel = F.normalize(self.pixel(torch.cat(stack, dim=1)), dim=1)  # (B, dim, h/8, w/8)
        text = F.normalize(self.text(cls), dim=1)  # (B, dim)
        logits = self.log_scale.exp() * torch.einsum("bchw,bc->bhw", pixel, text) + self.bias
        size = feats[1].shape[-2:]
        return F.interpolate(logits[:, None], size=size, mode="bilinear", align_corners=False)[:, 0]


def _decode(
    path: nn.Module,
    feats: list[torch.Tensor],
    cls: torch.Tensor,
    mask_head: bool,
    similarity: MaskSimilarity | None = None,
) -> tuple[torch.Tensor, torch.Tensor | None]:
    """One path's maps (B, 4, h/2, w/2), the quality gated by the target mask with
    ``mask_head``, and the mask's logits (B, h/2, w/2) (None without it); ``similarity``
    gives those logits in place of the head's fifth channel."""
    bottleneck = path.inject(_film(path.film, feats[-1], cls))
    films = [lambda x, f=f: _film(f, x, cls) for f in path.decoder_film]
    maps = path.head(path.decoder(bottleneck, feats[:-1], films or None))  # (B, 4|5, h/4, w/4)
    # (h/2, w/2 with decode_at_half)
    if similarity is not None:
        logits = similarity(feats, cls)[:, None]
        if logits.shape[-2:] != maps.shape[-2:]:
            logits = F.interpolate(
                logits, size=maps.shape[-2:], mode="bilinear", align_corners=False
            )
        maps = torch.cat([maps, logits], dim=1)
    if maps.shape[-2:] != feats[0].shape[-2:]:  # a quarter of the crop, to the maps' half
        maps = F.interpolate(maps, scale_factor=2.0, mode="bilinear", align_corners=False)
    if not mask_head:
        return maps, None
    mask = maps[:, 4]
    gated = maps[:, 0] * torch.sigmoid(mask)
    return torch.cat([gated[:, None], maps[:, 1:4]], dim=1), mask


def _path_mean(
    outs: list[tuple[torch.Tensor, torch.Tensor | None]],
) -> tuple[torch.Tensor, torch.Tensor | None]:
    """The mean of the paths' (maps, mask logits); one path's own tensors unchanged."""
    if len(outs) == 1:
        return outs[0]
    maps = torch.stack([m for m, _ in outs]).mean(0)
    masks = [k for _, k in outs]
    return maps, None if masks[0] is None else torch.stack(masks).mean(0)


DEPTH_SCALE = 0.05  # metres of relief per unit of the depth channel (objects stand 1-15 cm)


def depth_relief(depth: torch.Tensor) -> torch.Tensor:
    """(B, 1, h, w) depth, metres -> each row minus its median, in ``DEPTH_SCALE`` units,
    clipped to [-4, 4]: negative where something stands above the table."""
    table = depth.median(dim=-1, keepdim=True).values
    return ((depth - table) / DEPTH_SCALE).clamp(-4.0, 4.0)


def _film(linear: nn.Linear, x: torch.Tensor, cls: torch.Tensor) -> torch.Tensor:
    """``x * (1 + gamma) + beta`` with (gamma, beta) = linear(cls); x (B, C, h, w), cls (B, 384)."""
    gamma, beta = linear(cls)[:, :, None, None].chunk(2, dim=1)
    return x * (1 + gamma) + beta
