"""A dataset directory: `episode_XXXX.npz` files plus `manifest.json` (written last).

A directory without a manifest is unfinished and never loads as a dataset; the manifest
holds each episode's checksum, so an altered or truncated file is caught when it is read.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator, Optional

import numpy as np

from .. import io
from . import episode as ep

MANIFEST = "manifest.json"
FORMAT = "spanexp-dataset/1"


def episode_name(index: int) -> str:
    return f"episode_{index:04d}.npz"


@dataclass
class Dataset:
    root: Path
    manifest: dict[str, Any]

    @property
    def entries(self) -> list[dict[str, Any]]:
        return self.manifest["episodes"]

    def __len__(self) -> int:
        return len(self.entries)

    @property
    def joint_dim(self) -> int:
        return int(self.manifest["joint_dim"])

    @property
    def task(self) -> str:
        return str(self.manifest.get("task", "unknown"))

    @property
    def imported(self) -> bool:
        """Episodes from elsewhere (a robot's, through spanexp.data.eipl), not recorded in our simulator."""
        return self.manifest.get("situation") == "imported"

    def rebuild_hint(self) -> str:
        return self.manifest.get("command", f"rm -r {self.root} and run the command that made it")

    def episode(self, i: int, verify: bool = True) -> ep.Episode:
        entry = self.entries[i]
        return ep.load(
            self.root / entry["file"],
            rebuild_hint=self.rebuild_hint(),
            expect_sha256=entry["sha256"] if verify else None,
        )

    def __iter__(self) -> Iterator[ep.Episode]:
        for i in range(len(self)):
            yield self.episode(i)

    def arrays(self, indices: Optional[list[int]] = None) -> tuple[np.ndarray, np.ndarray]:
        """Stack episodes into images [N, T, H, W, 3] uint8 and joints [N, T, D] float32."""
        images, joints, _ = self.arrays_with_ghosts(indices, ghosts=False)
        return images, joints

    def arrays_with_ghosts(self, indices: Optional[list[int]] = None, ghosts: bool = True
                           ) -> tuple[np.ndarray, np.ndarray, Optional[np.ndarray]]:
        """`arrays()` and, read from the same files, the input frames with ghosts [N, views, T, H,
        W, 3] uint8 (sim/ghosts.py); None when the demos were recorded without them (or not asked)."""
        idx = list(range(len(self)) if indices is None else indices)
        eps = [self.episode(i) for i in idx]
        steps = {e.steps for e in eps}
        if len(steps) > 1:
            raise ValueError(f"{self.root}: episodes have different lengths {sorted(steps)}; models need equal T")
        images, joints = np.stack([e.images for e in eps]), np.stack([e.joints for e in eps])
        if not (ghosts and self.manifest.get("spec", {}).get("ghosts")):
            return images, joints, None
        for i, e in zip(idx, eps):
            g = e.extras.get("ghost_images")
            if g is None or g.ndim != 5 or g.shape[1:] != e.images.shape:
                raise ep.CorruptArtefact(f"{self.root / self.entries[i]['file']}: the manifest says the demos have "
                                         f"ghosts, this episode has no ghost frames [views, T, H, W, 3] of its images' shape. "
                                         f"Rebuild it with: {self.rebuild_hint()}")
        return images, joints, np.stack([e.extras["ghost_images"] for e in eps])

    def ghost_images(self, indices: Optional[list[int]] = None) -> Optional[np.ndarray]:
        """The input frames with ghosts alone (see `arrays_with_ghosts`)."""
        return self.arrays_with_ghosts(indices)[2]


def is_complete(root: str | os.PathLike) -> bool:
    return (Path(root) / MANIFEST).is_file()


def open_dataset(root: str | os.PathLike) -> Dataset:
    """Open a finished dataset, or fail saying what is wrong and how to make it."""
    root = Path(root)
    path = root / MANIFEST
    if not path.is_file():
        why = "does not exist" if not root.exists() else "has no manifest.json (collection did not finish)"
        raise FileNotFoundError(
            f"dataset {root} {why}: run `spanexp-collect` with the same task/situation/seed "
            "(it resumes an unfinished one), or import one with `python -m spanexp.data.eipl import SRC OUT`"
        )
    try:
        manifest = io.read_json(path)
    except ValueError as err:
        raise ep.CorruptArtefact(f"{path}: unreadable manifest ({err}); delete {root} and collect again") from None
    if manifest.get("format") != FORMAT:
        raise ep.CorruptArtefact(f"{path}: not a spanexp dataset manifest (format={manifest.get('format')!r})")
    return Dataset(root, manifest)


def write_manifest(root: Path, entries: list[dict[str, Any]], info: dict[str, Any]) -> Dataset:
    manifest = {
        "format": FORMAT,
        **info,
        "episodes": entries,
        "counts": {
            "episodes": len(entries),
            "expert_success": int(sum(bool(e.get("success", True)) for e in entries)),
            "frames": int(sum(e["steps"] for e in entries)),
        },
    }
    io.write_json(root / MANIFEST, manifest)
    return Dataset(root, manifest)
