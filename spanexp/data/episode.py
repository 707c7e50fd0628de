"""One recorded episode: images, joints and what the simulator knew, stored as one .npz."""
from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np

from .. import io


from ..io import CorruptArtefact  # noqa: F401  (re-exported: the data layer raises it)


@dataclass
class Episode:
    images: np.ndarray  # uint8 [T, H, W, 3]
    joints: np.ndarray  # float32 [T, D]: 7 measured arm joints + gripper command
    meta: dict[str, Any] = field(default_factory=dict)
    extras: dict[str, np.ndarray] = field(default_factory=dict)  # ground truth, targets

    def __post_init__(self) -> None:
        validate_arrays(self.images, self.joints, where=self.meta.get("name", "episode"))

    @property
    def steps(self) -> int:
        return int(self.images.shape[0])

    def to_bytes(self) -> bytes:
        arrays = {"images": self.images, "joints": self.joints, **self.extras}
        arrays["meta"] = np.frombuffer(json.dumps(self.meta, sort_keys=True).encode(), dtype=np.uint8)
        return io.npz_bytes(arrays)


def validate_arrays(images: np.ndarray, joints: np.ndarray, where: str) -> None:
    if images.dtype != np.uint8 or images.ndim != 4 or images.shape[-1] != 3:
        raise ValueError(f"{where}: images must be uint8 [T, H, W, 3], got {images.dtype} {list(images.shape)}")
    if joints.ndim != 2 or joints.shape[0] != images.shape[0]:
        raise ValueError(
            f"{where}: joints must be [T, D] with the same T as the images ({images.shape[0]}), got {list(joints.shape)}"
        )
    if not np.isfinite(joints).all():
        raise ValueError(f"{where}: joints hold NaN or inf values")


def save(path: str | os.PathLike, episode: Episode) -> str:
    """Write atomically; returns the file's sha256 for the manifest."""
    data = episode.to_bytes()
    io.write_bytes(path, data)
    return io.sha256_bytes(data)


def load(path: str | os.PathLike, rebuild_hint: str = "", expect_sha256: Optional[str] = None) -> Episode:
    """Read an episode; a damaged file raises CorruptArtefact naming the file and the fix."""
    path = Path(path)
    hint = f" Rebuild it with: {rebuild_hint}" if rebuild_hint else " Delete it and collect again."
    if expect_sha256 is not None and io.sha256_file(path) != expect_sha256:
        raise CorruptArtefact(f"{path}: checksum does not match the manifest (file altered or truncated).{hint}")
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (zipfile.BadZipFile, ValueError, OSError, EOFError) as err:
        raise CorruptArtefact(f"{path}: unreadable episode ({err}).{hint}") from None
    try:
        meta = json.loads(arrays.pop("meta").tobytes().decode())
        images, joints = arrays.pop("images"), arrays.pop("joints")
        return Episode(images, joints, meta, arrays)
    except (KeyError, ValueError) as err:
        raise CorruptArtefact(f"{path}: not a valid episode ({err}).{hint}") from None
