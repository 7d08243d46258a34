"""ALBEF-style fusion: text tokens attend to themselves, then to the image, giving a [CLS].

The input is any token sequence (B, T, 384) with a mask (B, T) (True where a token is real),
whose first token plays ALBEF's [CLS]: MiniLM's own [CLS] for text, or the [SUMMARY] token of
the speech student's projected Whisper sequence (issue 5). One layer, pre-norm: self-attention
over the tokens, cross-attention from the tokens to the image's bottleneck tokens, an MLP. The
output's first token is the fused [CLS] embedding (B, 384) that the teacher injects into its
bottleneck and the student distils.

Many commands about few images (the batched policies) take a shortcut with the same result to
float rounding: :meth:`Fusion.image_memory` projects an image's tokens to each layer's
cross-attention keys and values once, and :meth:`Fusion.cls_from_memory` fuses each command
with its image's memory, carrying only the [CLS] token through the last layer's
cross-attention and MLP (the other tokens' outputs are never read).
"""

from __future__ import annotations

from typing import cast

import torch
from torch import nn
from torch.nn import functional as F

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

    def image_memory(self, image: torch.Tensor) -> list[tuple[torch.Tensor, torch.Tensor]]:
        """Per layer, the cross-attention keys and values (B, heads, h*w, dim / heads) of the
        image tokens of ``image`` (B, C, h, w): what the [CLS] reads of the image."""
        img = self.image_proj(image.flatten(2).transpose(1, 2))  # (B, h*w, dim)
        img = img + self.image_pos[:, : img.shape[1]]
        return [cast(_FusionLayer, layer).memory(img) for layer in self.layers]

    def cls_from_memory(
        self,
        tokens: torch.Tensor,
        mask: torch.Tensor,
        memory: list[tuple[torch.Tensor, torch.Tensor]],
    ) -> torch.Tensor:
        """:meth:`forward`'s fused [CLS] (B, dim) from tokens (B, T, dim), mask (B, T) and the
        :meth:`image_memory` of each row's image (B rows, gathered by the caller)."""
        x = tokens
        pad = ~mask.bool()
        for k, (layer, (keys, values)) in enumerate(zip(self.layers, memory, strict=True)):
            layer = cast(_FusionLayer, layer)
            x = layer.attend_text(x, pad)
            if k == len(self.layers) - 1:
                x = x[:, :1]  # only the [CLS] is read after the last layer
            x = layer.read_image(x, keys, values)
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

    def _heads(self, x: torch.Tensor) -> torch.Tensor:  # (B, L, dim) -> (B, heads, L, d)
        b, n, dim = x.shape
        heads = self.cross_attn.num_heads
        return x.view(b, n, heads, dim // heads).transpose(1, 2)

    def memory(self, img: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The cross-attention's keys and values (B, heads, L, d) of image tokens (B, L, dim),
        projected as :class:`~torch.nn.MultiheadAttention` projects them."""
        w, b = self.cross_attn.in_proj_weight, self.cross_attn.in_proj_bias
        dim = img.shape[-1]
        keys = F.linear(img, w[dim : 2 * dim], b[dim : 2 * dim])
        values = F.linear(img, w[2 * dim :], b[2 * dim :])
        return self._heads(keys), self._heads(values)

    def read_image(self, x: torch.Tensor, keys: torch.Tensor, values: torch.Tensor) -> torch.Tensor:
        """The cross-attention (from :meth:`memory`'s keys and values) and the MLP of
        :meth:`forward`, on tokens (B, T, dim) that have attended to themselves."""
        b, t, dim = x.shape
        w, bias = self.cross_attn.in_proj_weight, self.cross_attn.in_proj_bias
        q = self._heads(F.linear(self.n2(x), w[:dim], bias[:dim]))
        a = F.scaled_dot_product_attention(q, keys, values)  # (B, heads, T, d)
        x = x + self.cross_attn.out_proj(a.transpose(1, 2).reshape(b, t, dim))
        return x + self.mlp(self.n3(x))
