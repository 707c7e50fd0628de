"""Pictures of a dataset for people: a contact sheet PNG and an MP4 of one episode."""
from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np

from .. import io
from . import dataset as ds


def upscale(frame: np.ndarray, size: int) -> np.ndarray:
    return cv2.resize(frame, (size, size), interpolation=cv2.INTER_NEAREST)


def contact_sheet(dataset: ds.Dataset, path: str | os.PathLike, episodes: int = 6, frames: int = 8,
                  tile: int = 128) -> Path:
    """Rows = episodes (spread over the positions), columns = evenly spaced frames."""
    n = len(dataset)
    rows = sorted({int(round(x)) for x in np.linspace(0, n - 1, min(episodes, n))})
    grid = []
    for i in rows:
        e = dataset.episode(i)
        cols = np.linspace(0, e.steps - 1, frames).round().astype(int)
        tiles = [upscale(e.images[t], tile) for t in cols]
        label = f"{e.meta.get('block_position')}" + (f"->{e.meta['place_position']}" if e.meta.get("place_position") else "")
        cv2.putText(tiles[0], label, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
        grid.append(np.concatenate(tiles, axis=1))
    sheet = np.concatenate(grid, axis=0)
    return write_png(path, sheet)


def write_png(path: str | os.PathLike, rgb: np.ndarray) -> Path:
    ok, buf = cv2.imencode(".png", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    if not ok:
        raise RuntimeError(f"could not encode {path}")
    io.write_bytes(path, buf.tobytes())
    return Path(path)


def write_mp4(path: str | os.PathLike, frames: np.ndarray, size: int = 384, fps: int = 10) -> Path:
    """RGB frames [T, H, W, 3] -> an MP4 a person can watch (upscaled, 10 fps = real time)."""
    path = Path(path)
    with io.atomic_path(path) as tmp:
        tmp_mp4 = Path(str(tmp) + ".mp4")  # OpenCV picks the container from the suffix
        writer = cv2.VideoWriter(str(tmp_mp4), cv2.VideoWriter_fourcc(*"mp4v"), fps, (size, size))
        if not writer.isOpened():
            raise RuntimeError("OpenCV could not open an MP4 writer (mp4v); is opencv built with FFMPEG?")
        for f in frames:
            writer.write(cv2.cvtColor(upscale(f, size), cv2.COLOR_RGB2BGR))
        writer.release()
        os.replace(tmp_mp4, tmp)
    return path


def write_preview(dataset: ds.Dataset) -> tuple[Path, Path]:
    """`preview.png` and `preview.mp4` next to the dataset's episodes."""
    sheet = contact_sheet(dataset, dataset.root / "preview.png")
    video = write_mp4(dataset.root / "preview.mp4", dataset.episode(0).images)
    return sheet, video
