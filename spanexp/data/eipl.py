"""EIPL's array layout (ogata-lab/eipl), so recordings from a real robot train the same models.

`images.npy` uint8 [N, T, H, W, 3], `joints.npy` float32 [N, T, D], `joint_bounds.npy`
[2, D] (row 0 = min, row 1 = max over all episodes).
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Optional

import numpy as np

from .. import io
from . import dataset as ds
from . import episode as ep


def export_eipl(dataset: ds.Dataset, out_dir: str | os.PathLike) -> Path:
    """Write the dataset's images/joints/bounds in EIPL's layout (each file atomically)."""
    out = Path(out_dir)
    images, joints = dataset.arrays()
    bounds = np.stack([joints.min(axis=(0, 1)), joints.max(axis=(0, 1))]).astype(np.float32)
    for name, arr in (("images", images), ("joints", joints.astype(np.float32)), ("joint_bounds", bounds)):
        with io.atomic_path(out / f"{name}.npy") as tmp, open(tmp, "wb") as f:
            np.save(f, arr, allow_pickle=False)  # a file object: np.save would append .npy to a name
    return out


def import_eipl(src_dir: str | os.PathLike, out_dir: str | os.PathLike, task: str = "imported",
                meta: Optional[list[dict[str, Any]]] = None) -> ds.Dataset:
    """Turn an EIPL-layout folder into a spanexp dataset directory with a manifest."""
    src = Path(src_dir)
    for name in ("images.npy", "joints.npy"):
        if not (src / name).is_file():
            raise FileNotFoundError(f"{src / name} is missing: an EIPL folder holds images.npy and joints.npy")
    images = np.load(src / "images.npy", allow_pickle=False)
    joints = np.load(src / "joints.npy", allow_pickle=False).astype(np.float32)
    if images.ndim != 5 or images.shape[:2] != joints.shape[:2]:
        raise ValueError(
            f"{src}: images {list(images.shape)} and joints {list(joints.shape)} do not match EIPL's "
            "[N, T, H, W, 3] and [N, T, D]"
        )
    if images.dtype != np.uint8:
        raise ValueError(f"{src}/images.npy is {images.dtype}; EIPL stores uint8 images in 0..255")
    out = Path(out_dir)
    entries = []
    for i in range(images.shape[0]):
        extra = (meta or [{}] * images.shape[0])[i]
        episode = ep.Episode(images[i], joints[i], {"name": ds.episode_name(i), "task": task,
                                                    "block_position": extra.get("block_position"),
                                                    "place_position": extra.get("place_position"),
                                                    "success": True, **extra})
        sha = ep.save(out / ds.episode_name(i), episode)
        entries.append({"file": ds.episode_name(i), "sha256": sha, "steps": episode.steps,
                        "block_position": episode.meta.get("block_position"),
                        "place_position": episode.meta.get("place_position"), "success": True})
    info = {"task": task, "situation": "imported", "seed": None, "image_size": int(images.shape[2]),
            "joint_dim": int(joints.shape[2]), "episode_steps": int(images.shape[1]),
            "source": str(src), "key": io.sha256_file(src / "joints.npy")[:10],
            "command": f"python -c 'from spanexp.data.eipl import import_eipl; import_eipl(\"{src}\", \"{out}\")'"}
    return ds.write_manifest(out, entries, info)
