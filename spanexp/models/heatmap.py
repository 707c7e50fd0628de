"""Gaussian heatmaps around points: the inverse of the spatial softmax (paper's decoder)."""
from __future__ import annotations

import torch
from torch import nn

from .spatial_softmax import coordinate_grid


class GaussianHeatmap(nn.Module):
    """points [N, k, 2] (x = column, y = row, in [0, 1]) -> maps [N, k, H, W].

    Each map is exp(-|grid - p|^2 / size): 1 at the point, falling with distance measured
    in image units ([0, 1] across the map).
    """

    def __init__(self, height: int, width: int, size: float = 0.1):
        super().__init__()
        if size <= 0:
            raise ValueError(f"heatmap size={size} must be > 0")
        self.height, self.width, self.size = height, width, size
        xs, ys = coordinate_grid(height, width)
        self.register_buffer("xs", xs.view(1, 1, 1, width), persistent=False)
        self.register_buffer("ys", ys.view(1, 1, height, 1), persistent=False)

    def forward(self, points: torch.Tensor) -> torch.Tensor:
        px = points[..., 0, None, None]
        py = points[..., 1, None, None]
        dist2 = (self.xs - px) ** 2 + (self.ys - py) ** 2
        return torch.exp(-dist2 / self.size)
