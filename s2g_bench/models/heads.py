"""The grasp head: decoder features -> quality, cos 2theta, sin 2theta and width maps."""

from __future__ import annotations

import torch
from torch import nn

from s2g_bench.models.unet import conv_bn


class GraspHead(nn.Module):
    """(B, C, h, w) -> (B, 4, h, w) raw maps (no activation: the MSE targets are 0-1 and -1-1)."""

    def __init__(self, channels: int) -> None:
        super().__init__()
        self.body = conv_bn(channels, channels)
        self.out = nn.Conv2d(channels, 4, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.out(self.body(x))
