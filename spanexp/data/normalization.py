"""How joints and frames become model inputs: min-max joint scaling and uint8 frames to floats.

Plain numpy/torch, apart from the datamodule, so that a policy in an evaluation worker scales
its inputs without importing Lightning (about 2.5 s of a process's start).
"""
from __future__ import annotations

import numpy as np
import torch


def fit_bounds(joints: np.ndarray, margin: float = 0.05, min_range: float = 1e-3) -> np.ndarray:
    """[2, D] (min, max) over episodes and time, widened by `margin` of the range on each side."""
    lo, hi = joints.min(axis=(0, 1)), joints.max(axis=(0, 1))
    span = np.maximum(hi - lo, min_range)
    return np.stack([lo - margin * span, hi + margin * span]).astype(np.float32)


def normalize(joints, bounds):
    return (joints - bounds[0]) / (bounds[1] - bounds[0])


def denormalize(joints, bounds):
    return joints * (bounds[1] - bounds[0]) + bounds[0]


def to_model_images(images_uint8: torch.Tensor) -> torch.Tensor:
    """uint8 [..., H, W, 3] -> float [..., 3, H, W] in [0, 1]."""
    return images_uint8.movedim(-1, -3).float().div_(255.0)
