"""Loggers (csv default, tensorboard, wandb offline) with the run's choices as tags/config."""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Optional

from omegaconf import DictConfig


def make_logger(cfg: DictConfig, save_dir: Path, run_name: str, choices: dict[str, Any],
                group: Optional[str] = None):
    """One Lightning logger, writing under `save_dir` only."""
    kind = str(cfg.logger.kind)
    if kind == "none":
        return False
    if kind == "csv":
        return _resumable_csv_logger(save_dir)
    if kind == "tensorboard":
        from lightning.pytorch.loggers import TensorBoardLogger

        return TensorBoardLogger(save_dir=str(save_dir), name="tensorboard", version="", default_hp_metric=False)
    if kind == "wandb":
        from lightning.pytorch.loggers import WandbLogger

        if cfg.logger.get("offline", True):
            os.environ["WANDB_MODE"] = "offline"  # for the whole process, as wandb reads it
        tags = [f"{k}={v}" for k, v in choices.items()]
        return WandbLogger(project=str(cfg.logger.get("project", "spanexp")), entity=cfg.logger.get("entity"),
                           save_dir=str(save_dir), name=run_name, group=group, tags=tags,
                           offline=bool(cfg.logger.get("offline", True)), config=choices)
    raise ValueError(f"logger.kind={kind!r} is unknown: use csv, tensorboard, wandb or none")


def _resumable_csv_logger(save_dir: Path):
    """Lightning's CSV writer deletes an existing metrics.csv, so a training resumed after a kill
    would lose the rows of every epoch before it. This one keeps them and appends."""
    import csv
    import warnings

    from lightning.pytorch.loggers import CSVLogger

    class ResumableCSVLogger(CSVLogger):
        @property
        def experiment(self):
            if self._experiment is None:
                path = Path(self.log_dir) / "metrics.csv"
                kept = path.with_name("metrics.kept.csv")  # survives a kill between the two renames
                if path.is_file():
                    os.replace(path, kept)
                with warnings.catch_warnings():  # "previous log files ... will be deleted": not here
                    warnings.filterwarnings("ignore", message="Experiment logs directory")
                    writer = CSVLogger.experiment.fget(self)
                if kept.is_file():
                    os.replace(kept, path)
                    with open(path, newline="") as f:
                        writer.metrics_keys = sorted(next(csv.reader(f), []))  # appends under this header
            return self._experiment

    return ResumableCSVLogger(save_dir=str(save_dir), name="csv", version="")


def finish(logger) -> None:
    """wandb needs an explicit finish per job in a multirun, or the next job logs into this run."""
    if logger and type(logger).__name__ == "WandbLogger":
        import wandb

        wandb.finish()
