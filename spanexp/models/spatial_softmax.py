"""2-D spatial softmax: k feature maps -> k attention points (x, y) in [0, 1].

x is the column, y the row, both measured so that 0 is the first pixel centre and 1 the
last: a single bright pixel at row r, column c of a W-wide map gives (c / (W-1), r / (H-1)).
"""
from __future__ import annotations

import math

import torch
from torch import nn


def coordinate_grid(height: int, width: int, device=None, dtype=None) -> tuple[torch.Tensor, torch.Tensor]:
    """(xs [W], ys [H]) pixel-centre coordinates in [0, 1]."""
    xs = torch.linspace(0.0, 1.0, width, device=device, dtype=dtype)
    ys = torch.linspace(0.0, 1.0, height, device=device, dtype=dtype)
    return xs, ys


class SpatialSoftmax(nn.Module):
    """Softmax over each map's pixels, then the expected (x, y) under it.

    `temperature` divides the logits: the paper's sharp 1e-4 makes it nearly an argmax;
    `learnable=True` (Levine et al., Finn et al.) learns it, stored as a log.
    """

    def __init__(self, temperature: float = 1e-4, learnable: bool = False):
        super().__init__()
        if temperature <= 0:
            raise ValueError(f"temperature={temperature} must be > 0")
        log_t = torch.tensor(math.log(temperature))
        if learnable:
            self.log_temperature = nn.Parameter(log_t)
        else:
            self.register_buffer("log_temperature", log_t)

    @property
    def temperature(self) -> torch.Tensor:
        return self.log_temperature.exp()

    def forward(self, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """features [N, k, H, W] -> points [N, k, 2] (x, y), attention maps [N, k, H, W]."""
        n, k, h, w = features.shape
        logits = features.float().reshape(n, k, h * w) / self.temperature
        attention = torch.softmax(logits, dim=-1).reshape(n, k, h, w)
        xs, ys = coordinate_grid(h, w, features.device, attention.dtype)
        x = (attention.sum(dim=2) * xs).sum(dim=-1)
        y = (attention.sum(dim=3) * ys).sum(dim=-1)
        return torch.stack([x, y], dim=-1), attention
