"""EIPL's array layout (ogata-lab/eipl), so recordings from a real robot train the same models.

`images.npy` uint8 [N, T, H, W, 3], `joints.npy` float32 [N, T, D], `joint_bounds.npy`
[2, D] (row 0 = min, row 1 = max over all episodes).
"""
from __future__ import annotations

import os
import sys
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
    if images.shape[2] != images.shape[3] or images.shape[4] != 3:
        raise ValueError(f"{src}/images.npy holds {images.shape[2]}x{images.shape[3]} frames of {images.shape[4]} "
                         "channels: the models read square RGB frames [N, T, H, H, 3]; crop or resize them first")
    if not np.isfinite(joints).all():
        bad = sorted({int(i) for i in np.argwhere(~np.isfinite(joints))[:, 0]})
        raise ValueError(f"{src}/joints.npy has NaN or infinite values in episodes {bad}: drop or repair them first")
    out = Path(out_dir)
    key = io.sha256_file(src / "joints.npy")[:10]
    existing = _existing(out, key)
    if existing is not None:
        return existing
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
            "source": str(src), "key": key, "command": f"python -m spanexp.data.eipl import {src} {out}"}
    return ds.write_manifest(out, entries, info)


def _existing(out: Path, key: str) -> Optional[ds.Dataset]:
    """The dataset already imported from these joints into `out`, or None for an empty folder (or
    one an interrupted import left episodes in). Anything else there is refused, never written over."""
    if ds.is_complete(out):
        have = ds.open_dataset(out)
        if have.manifest.get("key") == key:
            return have
        raise FileExistsError(f"{out} already holds a dataset ({have.manifest.get('source') or 'recorded'}, "
                              f"{len(have)} episodes): import into another folder, or delete that one first")
    others = [p.name for p in out.iterdir() if not p.name.startswith("episode_")] if out.is_dir() else []
    if out.exists() and (not out.is_dir() or others):
        raise FileExistsError(f"{out} is not an empty folder ({', '.join(sorted(others)[:3]) or 'a file'}): give a "
                              "new folder for the imported dataset")
    return None


def main(argv: Optional[list[str]] = None) -> int:
    """`python -m spanexp.data.eipl import SRC OUT` / `export DATASET OUT`."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m spanexp.data.eipl", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="verb", required=True)
    imp = sub.add_parser("import", help="an EIPL folder (images.npy, joints.npy) -> a spanexp dataset directory")
    imp.add_argument("src")
    imp.add_argument("out")
    imp.add_argument("--task", default="imported", help="the task name written into the manifest")
    exp = sub.add_parser("export", help="a spanexp dataset directory -> EIPL's layout")
    exp.add_argument("dataset")
    exp.add_argument("out")
    args = parser.parse_args(argv)
    try:
        if args.verb == "import":
            data = import_eipl(args.src, args.out, task=args.task)
            print(f"{data.root}: {len(data)} episodes, image_size {data.manifest['image_size']}, joint_dim "
                  f"{data.joint_dim}; train with spanexp-train dataset_dir={data.root} "
                  f"task.image_size={data.manifest['image_size']} task.joint_dim={data.joint_dim} selection=off")
        else:
            print(export_eipl(ds.open_dataset(args.dataset), args.out))
    except (FileNotFoundError, FileExistsError, ValueError) as err:
        print(f"python -m spanexp.data.eipl: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
