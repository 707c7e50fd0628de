"""What the simulator lets us measure beyond the paper: where the attention points look.

For each point and frame: the distance in image pixels to the nearest task object (block,
sheet, hand), and the frame-to-frame jitter of the point, averaged over a rollout.
"""
from __future__ import annotations

import numpy as np


def point_stats(points_px: np.ndarray, objects_px: np.ndarray) -> dict:
    """points_px [T, k, 2], objects_px [T, M, 2] (pixels) -> per-point means and overall."""
    d = np.linalg.norm(points_px[:, :, None, :] - objects_px[:, None, :, :], axis=-1).min(axis=-1)  # [T, k]
    jitter = np.linalg.norm(np.diff(points_px, axis=0), axis=-1) if len(points_px) > 1 else np.zeros((1, points_px.shape[1]))
    return {
        "object_distance_px": d.mean(axis=0).round(3).tolist(),
        "jitter_px": jitter.mean(axis=0).round(3).tolist(),
        "mean_object_distance_px": float(d.mean()),
        "mean_jitter_px": float(jitter.mean()),
    }
