"""The grasp head: decoder features -> quality, cos 2theta, sin 2theta and width maps (and,
optionally, the logit of the named object's mask)."""

from __future__ import annotations

import torch
from torch import nn

from s2g_bench.models.unet import conv_bn


class GraspHead(nn.Module):
    """(B, C, h, w) -> (B, outputs, h, w) raw maps (no activation: the MSE targets are 0-1 and
    -1-1); ``outputs`` 5 adds the target-mask logit."""

    def __init__(self, channels: int, outputs: int = 4) -> None:
        super().__init__()
        self.body = conv_bn(channels, channels)
        self.out = nn.Conv2d(channels, outputs, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.out(self.body(x))
