"""Pictures from arrays: attention points on frames (paper Fig. 5), strips, LSTM-state PCA.

Encoder points are red circles, predicted points blue crosses, as in the paper.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Optional

import cv2
import numpy as np

from ..data.preview import upscale, write_mp4, write_png

RED, BLUE = (230, 40, 40), (40, 90, 255)


def draw_points(frame: np.ndarray, enc_px: Optional[np.ndarray], pred_px: Optional[np.ndarray],
                size: int = 256) -> np.ndarray:
    """One frame upscaled to `size` with points (image pixel coordinates) drawn on it."""
    img = upscale(frame, size).copy()
    s = size / frame.shape[1]
    if enc_px is not None:
        for x, y in enc_px:
            cv2.circle(img, (int(round((x + 0.5) * s)), int(round((y + 0.5) * s))), max(3, size // 50), RED, 2, cv2.LINE_AA)
    if pred_px is not None:
        for x, y in pred_px:
            c, r, d = int(round((x + 0.5) * s)), int(round((y + 0.5) * s)), max(3, size // 60)
            cv2.line(img, (c - d, r - d), (c + d, r + d), BLUE, 2, cv2.LINE_AA)
            cv2.line(img, (c - d, r + d), (c + d, r - d), BLUE, 2, cv2.LINE_AA)
    return img


def attention_frames(frames: np.ndarray, enc_px: Optional[np.ndarray], pred_px: Optional[np.ndarray],
                     size: int = 256) -> np.ndarray:
    """frames [T, H, W, 3]; enc_px [T-1, k, 2] (points seen at t); pred_px [T-1, k, 2] (for t+1)."""
    out = []
    for t, f in enumerate(frames):
        e = enc_px[t] if enc_px is not None and t < len(enc_px) else None
        p = pred_px[t - 1] if pred_px is not None and 0 < t <= len(pred_px) else None
        out.append(draw_points(f, e, p, size))
    return np.stack(out)


def write_attention_video(path: str | os.PathLike, frames, enc_px, pred_px) -> Path:
    return write_mp4(path, attention_frames(frames, enc_px, pred_px), size=256)


def write_strip(path: str | os.PathLike, rows: list[tuple[str, np.ndarray]], every: int = 33, size: int = 160) -> Path:
    """Rows of frames every `every` steps (3.3 s, as paper Fig. 5), each row labelled."""
    lines = []
    for label, frames in rows:
        tiles = [upscale(frames[t], size) if frames[t].shape[0] != size else frames[t]
                 for t in range(0, len(frames), every)]
        tiles = [cv2.resize(t, (size, size)) for t in tiles]
        cv2.putText(tiles[0], label, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
        lines.append(np.concatenate(tiles, axis=1))
    width = max(l.shape[1] for l in lines)
    lines = [np.pad(l, ((0, 0), (0, width - l.shape[1]), (0, 0))) for l in lines]
    return write_png(path, np.concatenate(lines, axis=0))


def write_pca(path: str | os.PathLike, states: list[np.ndarray], labels: list[str], title: str) -> Path:
    """LSTM states [T, H] per trial -> PC1/PC2 trajectories coloured by label (paper Fig. 6)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from sklearn.decomposition import PCA

    stacked = np.concatenate(states)
    pca = PCA(n_components=2).fit(stacked)
    fig, ax = plt.subplots(figsize=(5, 4.5), dpi=120)
    names = sorted(set(labels))
    cmap = plt.get_cmap("viridis", max(2, len(names)))
    seen = set()
    for s, lab in zip(states, labels):
        z = pca.transform(s)
        i = names.index(lab)
        ax.plot(z[:, 0], z[:, 1], "-", color=cmap(i), alpha=0.6, lw=1, label=None if lab in seen else lab)
        ax.plot(z[0, 0], z[0, 1], "o", color=cmap(i), ms=3)
        seen.add(lab)
    ax.set_xlabel(f"PC1 ({pca.explained_variance_ratio_[0]:.0%})")
    ax.set_ylabel(f"PC2 ({pca.explained_variance_ratio_[1]:.0%})")
    ax.set_title(title)
    ax.legend(title="block", fontsize=8)
    fig.tight_layout()
    from .. import io

    path = Path(path)
    with io.atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return path


def write_joint_plot(path: str | os.PathLike, true: np.ndarray, pred: np.ndarray, title: str) -> Path:
    """true [T, D], pred [T-1, D] (pred[t] is the prediction for t+1), one panel per joint."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .. import io

    d = true.shape[1]
    fig, axes = plt.subplots(2, (d + 1) // 2, figsize=(12, 4.5), sharex=True)
    for j, ax in enumerate(axes.flat[:d]):
        ax.plot(true[:, j], "k-", lw=1, label="true")
        ax.plot(np.arange(1, len(pred) + 1), pred[:, j], "r--", lw=1, label="predicted")
        ax.set_title("gripper" if j == d - 1 else f"j{j + 1}", fontsize=9)
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    with io.atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
    return path


def write_image_pairs(path: str | os.PathLike, true: np.ndarray, pred: np.ndarray, every: int = 11,
                      size: int = 128) -> Path:
    """Top row true frames t+1, bottom row predicted frames, uint8 [T, H, W, 3] each."""
    idx = range(0, len(pred), every)
    top = np.concatenate([upscale(true[i], size) for i in idx], axis=1)
    bottom = np.concatenate([upscale(pred[i], size) for i in idx], axis=1)
    return write_png(path, np.concatenate([top, bottom], axis=0))
