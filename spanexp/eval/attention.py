"""What the simulator lets us measure beyond the paper: where the attention points look.

For each point and frame: the distance in image pixels to the nearest task object (block,
sheet, hand), and the frame-to-frame jitter of the point, averaged over a rollout.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np


START_STEPS = 10  # "at the start": before the arm carries points across the scene


def point_stats(points_px: np.ndarray, objects_px: np.ndarray, names: Sequence[str] = ()) -> dict:
    """points_px [T, k, 2], objects_px [T, M, 2] (pixels) -> per-point means and overall, and,
    with `names` for the M objects, each object's distance to its nearest point over the first
    START_STEPS frames: does any point read the sheet at all (a net with none cannot know where
    to place; results/README.md, session 15)?"""
    full = np.linalg.norm(points_px[:, :, None, :] - objects_px[:, None, :, :], axis=-1)  # [T, k, M]
    d = full.min(axis=-1)  # [T, k]
    jitter = np.linalg.norm(np.diff(points_px, axis=0), axis=-1) if len(points_px) > 1 else np.zeros((1, points_px.shape[1]))
    return {
        "object_distance_px": d.mean(axis=0).round(3).tolist(),
        "jitter_px": jitter.mean(axis=0).round(3).tolist(),
        "mean_object_distance_px": float(d.mean()),
        "mean_jitter_px": float(jitter.mean()),
        **({"start_nearest_point_px": {n: round(float(v), 3) for n, v in
                                        zip(names, full[:START_STEPS].min(axis=1).mean(axis=0))}} if names else {}),
    }
