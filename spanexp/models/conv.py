"""Convolution stacks shared by the nets: valid padding (the paper: padding helps CNNs hide
position, so SPAN uses none) and LeakyReLU.

The LeakyReLUs work in place: a convolution's backward needs its input, not its output, so
overwriting the output loses nothing, and training stores one tensor per layer instead of two
(SPAN's peak memory per training pass 1.73 -> 1.3 GB, benchmarks/train_step.py)."""
from __future__ import annotations

from typing import Sequence

from torch import nn


def conv_stack(channels: Sequence[int], kernel: int | Sequence[int] = 3, stride: int | Sequence[int] = 1,
               padding: int = 0, last_activation: bool = True) -> nn.Sequential:
    """Conv(c0->c1), LReLU, ..., Conv(c[-2]->c[-1]) [, LReLU]."""
    n = len(channels) - 1
    kernels = [kernel] * n if isinstance(kernel, int) else list(kernel)
    strides = [stride] * n if isinstance(stride, int) else list(stride)
    layers: list[nn.Module] = []
    for i in range(n):
        layers.append(nn.Conv2d(channels[i], channels[i + 1], kernels[i], strides[i], padding))
        if i < n - 1 or last_activation:
            layers.append(nn.LeakyReLU(0.3, inplace=True))
    return nn.Sequential(*layers)


def deconv_stack(channels: Sequence[int], kernel: int = 3, stride: int = 1, padding: int = 0,
                 output_padding: int = 0) -> nn.Sequential:
    """ConvTranspose(c0->c1), LReLU, ..., ConvTranspose(->c[-1]), Sigmoid (images in [0, 1])."""
    layers: list[nn.Module] = []
    n = len(channels) - 1
    for i in range(n):
        layers.append(nn.ConvTranspose2d(channels[i], channels[i + 1], kernel, stride, padding, output_padding))
        layers.append(nn.LeakyReLU(0.3, inplace=True) if i < n - 1 else nn.Sigmoid())
    return nn.Sequential(*layers)


def valid_size(size: int, kernels: Sequence[int], strides: Sequence[int] | None = None) -> int:
    """Spatial size after valid convolutions."""
    for i, k in enumerate(kernels):
        s = 1 if strides is None else strides[i]
        size = (size - k) // s + 1
    return size
