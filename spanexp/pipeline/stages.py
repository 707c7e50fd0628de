"""The job's stages (collect -> train -> eval), each cached by a hash of what determines it."""
from __future__ import annotations

import sys
from pathlib import Path

from omegaconf import DictConfig

from .. import io
from ..data import dataset as ds
from ..data import preview
from ..data.collect import collect
from . import specs


def dataset_dir(cfg: DictConfig) -> Path:
    """Where the demos of this config live: `data_dir/<task>-<situation>-s<seed>-<hash>`."""
    if cfg.get("dataset_dir"):
        return Path(cfg.dataset_dir)
    spec = specs.collect_spec(cfg)
    name = f"{spec.task.name}-{spec.situation.name}-s{spec.seed}-{io.config_hash(spec.key())}"
    return Path(cfg.paths.data_dir) / name


def collect_command(cfg: DictConfig) -> str:
    return (f"spanexp-collect task={cfg.task.name} situation={cfg.situation.name} seed={cfg.seed} "
            f"dataset_dir={dataset_dir(cfg)}")


def collect_stage(cfg: DictConfig, progress: bool = True) -> ds.Dataset:
    """Collect the demos (or find them cached) and write the preview next to them."""
    spec = specs.collect_spec(cfg)
    root = dataset_dir(cfg)
    if root.exists() and not ds.is_complete(root):
        print(f"[spanexp] resuming unfinished collection in {root}", file=sys.stderr)
    dataset = collect(spec, root, n_workers=int(cfg.get("n_workers", 1)), command=collect_command(cfg),
                      progress=progress)
    if cfg.get("preview", True) and not (root / "preview.mp4").is_file():
        preview.write_preview(dataset)
    return dataset
