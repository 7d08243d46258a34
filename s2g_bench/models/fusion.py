"""ALBEF-style fusion: text tokens attend to themselves, then to the image, giving a [CLS].

The input is any token sequence (B, T, 384) with a mask (B, T) (True where a token is real),
whose first token plays ALBEF's [CLS]: MiniLM's own [CLS] for text, or the [SUMMARY] token of
the speech student's projected Whisper sequence (issue 5). One layer, pre-norm: self-attention
over the tokens, cross-attention from the tokens to the image's bottleneck tokens, an MLP. The
output's first token is the fused [CLS] embedding (B, 384) that the teacher injects into its
bottleneck and the student distils.
"""

from __future__ import annotations

from typing import cast

import torch
from torch import nn

TOKEN_DIM = 384


class Fusion(nn.Module):
    """Args: image_dim: channels of the image tokens; dim: token width; heads; layers."""

    def __init__(
        self, image_dim: int, dim: int = TOKEN_DIM, heads: int = 6, layers: int = 1
    ) -> None:
        super().__init__()
        self.image_proj = nn.Linear(image_dim, dim)
        self.image_pos = nn.Parameter(torch.zeros(1, 256, dim))  # learned, up to 256 image tokens
        self.dim, self.heads = dim, heads
        self.layers = nn.ModuleList(_FusionLayer(dim, heads) for _ in range(layers))
        self.norm = nn.LayerNorm(dim)

    def add_layer(self) -> None:
        """Appends a layer from fresh initial weights (after the others, before the norm)."""
        self.layers.append(_FusionLayer(self.dim, self.heads))

    def forward(
        self, tokens: torch.Tensor, mask: torch.Tensor, image: torch.Tensor
    ) -> torch.Tensor:
        """Fused [CLS] (B, dim) from tokens (B, T, dim), mask (B, T) bool, image (B, C, h, w)."""
        img = self.image_proj(image.flatten(2).transpose(1, 2))  # (B, h*w, dim)
        img = img + self.image_pos[:, : img.shape[1]]
        x = tokens
        pad = ~mask.bool()
        for layer in self.layers:
            x = layer(x, pad, img)
        return self.norm(x[:, 0])

    def query(self, tokens: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """(B, dim) the first token after the first layer's self-attention: the part of the
        fused [CLS] that the image has not yet touched (with one layer, the [CLS] is a function
        of this query and the image alone), from tokens (B, T, dim) and mask (B, T)."""
        first = cast(_FusionLayer, self.layers[0])  # ModuleList items are typed as Module
        return first.attend_text(tokens, ~mask.bool())[:, 0]


class _FusionLayer(nn.Module):
    def __init__(self, dim: int, heads: int) -> None:
        super().__init__()
        self.n1, self.n2, self.n3 = nn.LayerNorm(dim), nn.LayerNorm(dim), nn.LayerNorm(dim)
        self.self_attn = nn.MultiheadAttention(dim, heads, batch_first=True)
        self.cross_attn = nn.MultiheadAttention(dim, heads, batch_first=True)
        self.mlp = nn.Sequential(nn.Linear(dim, 2 * dim), nn.GELU(), nn.Linear(2 * dim, dim))

    def attend_text(self, x: torch.Tensor, pad: torch.Tensor) -> torch.Tensor:
        h = self.n1(x)
        return x + self.self_attn(h, h, h, key_padding_mask=pad, need_weights=False)[0]

    def forward(self, x: torch.Tensor, pad: torch.Tensor, img: torch.Tensor) -> torch.Tensor:
        x = self.attend_text(x, pad)
        h = self.n2(x)
        x = x + self.cross_attn(h, img, img, need_weights=False)[0]
        return x + self.mlp(self.n3(x))
