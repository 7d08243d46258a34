"""A small U-shaped convolutional encoder-decoder, trained from scratch, sized for a CPU.

The encoder halves the resolution four times (a stride-2 stem, then three stages of a stride-2
and a plain 3x3 convolution) and keeps each stage's output as a skip; the decoder upsamples
back to a quarter of the input resolution (by default) or to a half (``to_half``, the stem's
skip too), each step a 1x1 projection added to the skip (as in a feature pyramid, cheaper than
concatenation) and a 3x3 convolution. The text is injected at
the bottleneck and, through the decoder's ``stage_hooks``, after each stage (see ``teacher.py``).
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from torch import nn
from torch.nn import functional as F


def conv_bn(cin: int, cout: int, stride: int = 1, k: int = 3) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, k, stride, k // 2, bias=False),
        nn.BatchNorm2d(cout),
        nn.ReLU(inplace=True),
    )


class Encoder(nn.Module):
    """(B, C_in, H, W) -> features at H/2, H/4, H/8 and the bottleneck at H/16.

    Args:
        in_channels: Input channels (3 for RGB; 9 for the DWT subbands of a later issue).
        widths: Channels of the four stages.
    """

    def __init__(self, in_channels: int = 3, widths: tuple[int, ...] = (16, 32, 64, 128)) -> None:
        super().__init__()
        self.widths = tuple(widths)
        stages: list[nn.Module] = [conv_bn(in_channels, widths[0], 2)]
        for cin, cout in zip(widths[:-1], widths[1:], strict=True):
            stages.append(nn.Sequential(conv_bn(cin, cout, 2), conv_bn(cout, cout)))
        self.stages = nn.ModuleList(stages)

    def forward(self, x: torch.Tensor) -> list[torch.Tensor]:
        feats = []
        for stage in self.stages:
            x = stage(x)
            feats.append(x)
        return feats  # [H/2, H/4, H/8, H/16]


class Decoder(nn.Module):
    """Bottleneck plus skips -> (B, widths[1], H/4, W/4) features, or with ``to_half``
    (B, widths[0], H/2, W/2)."""

    def __init__(self, widths: tuple[int, ...] = (16, 32, 64, 128), to_half: bool = False) -> None:
        super().__init__()
        n, last = len(widths), 0 if to_half else 1
        self.lateral = nn.ModuleList(
            nn.Conv2d(widths[i], widths[i - 1], 1) for i in range(n - 1, last, -1)
        )
        self.smooth = nn.ModuleList(
            conv_bn(widths[i - 1], widths[i - 1]) for i in range(n - 1, last, -1)
        )

    def forward(
        self,
        bottleneck: torch.Tensor,
        skips: list[torch.Tensor],
        stage_hooks: list[Callable[[torch.Tensor], torch.Tensor]] | None = None,
    ) -> torch.Tensor:
        """``skips``: the encoder's features above the bottleneck, [H/2, H/4, H/8];
        ``stage_hooks``: one function per stage applied to its output (e.g. a FiLM)."""
        x = bottleneck
        no_hooks: list[Callable[[torch.Tensor], torch.Tensor] | None] = [None] * len(self.smooth)
        hooks = stage_hooks or no_hooks
        used = skips[len(skips) - len(self.smooth) :]  # the deepest ones, as many as stages
        stages = zip(self.lateral, self.smooth, reversed(used), hooks, strict=True)
        for lateral, smooth, skip, hook in stages:
            x = F.interpolate(
                lateral(x), size=skip.shape[-2:], mode="bilinear", align_corners=False
            )
            x = smooth(x + skip)
            if hook is not None:
                x = hook(x)
        return x
