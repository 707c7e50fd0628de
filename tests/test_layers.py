"""Geometry of the two layers the paper's idea rests on."""
from __future__ import annotations

import pytest
import torch

from spanexp.models.heatmap import GaussianHeatmap
from spanexp.models.spatial_softmax import SpatialSoftmax


@pytest.mark.parametrize("row,col", [(0, 0), (3, 40), (57, 10), (20, 57)])
def test_bright_pixel_gives_its_point(row, col):
    maps = torch.zeros(1, 2, 58, 58)
    maps[0, 0, row, col] = 1.0
    maps[0, 1, col, row] = 1.0  # transposed: x and y swap
    points, attention = SpatialSoftmax(1e-4)(maps)
    assert torch.allclose(points[0, 0], torch.tensor([col / 57, row / 57]), atol=1e-4)  # x is the column
    assert torch.allclose(points[0, 1], torch.tensor([row / 57, col / 57]), atol=1e-4)
    assert attention.shape == maps.shape and torch.allclose(attention.sum(dim=(2, 3)), torch.ones(1, 2))


def test_soft_temperature_averages():
    maps = torch.zeros(1, 1, 5, 5)
    points, _ = SpatialSoftmax(1e3)(maps)
    assert torch.allclose(points, torch.full((1, 1, 2), 0.5))


def test_learnable_temperature_gets_gradients():
    ssm = SpatialSoftmax(1.0, learnable=True)
    pts, _ = ssm(torch.randn(2, 3, 8, 8))
    pts.sum().backward()
    assert ssm.log_temperature.grad is not None


@pytest.mark.parametrize("x,y", [(0.0, 0.0), (0.25, 0.75), (1.0, 0.4)])
def test_heatmap_peaks_at_the_point(x, y):
    hm = GaussianHeatmap(58, 58, size=0.01)(torch.tensor([[[x, y]]]))
    r, c = divmod(int(hm[0, 0].argmax()), 58)
    assert (c, r) == (round(x * 57), round(y * 57))  # column from x, row from y
    assert torch.isclose(hm.max(), torch.tensor(1.0), atol=1e-2)


def test_heatmap_inverts_softmax():
    pts = torch.tensor([[[0.2, 0.7], [0.9, 0.1]]])
    hm = GaussianHeatmap(58, 58, size=1e-3)(pts)
    back, _ = SpatialSoftmax(1e-2)(torch.log(hm + 1e-12) * 1e-2)
    assert torch.allclose(back, pts, atol=0.02)


def test_bad_parameters():
    with pytest.raises(ValueError, match="temperature"):
        SpatialSoftmax(0.0)
    with pytest.raises(ValueError, match="size"):
        GaussianHeatmap(8, 8, size=-1)
