"""What a checkpoint keeps beyond Lightning's own, so that a training killed and re-run goes on
as the same run: the process-wide random streams and the fitting time so far.

Lightning restores weights, optimiser, schedule and epoch, but not these: the input noise and
patches would be drawn afresh from the seed, so a resumed training ended with other weights than
an uninterrupted one, and train.json's `seconds` counted only the last segment (results/README.md,
sessions 22-23).
"""
from __future__ import annotations

import os
import random
import shutil
import time
from pathlib import Path
from typing import Any, Optional

import numpy as np
import torch
from lightning.pytorch.callbacks import Callback, Checkpoint

from .. import io


LAST = "last.ckpt"


def save_checkpoint(trainer, path: Path) -> None:
    """Write beside `path`, then rename: a kill mid-write leaves the previous file whole."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    trainer.save_checkpoint(tmp, weights_only=False)  # the full state; left unset, Lightning logs a line per save
    os.replace(tmp, path)


class LastEveryEpoch(Checkpoint):
    """Writes `last.ckpt` at the end of every training epoch, atomically.

    Lightning's own `save_last` writes it only in a step where it also saved a top-k checkpoint:
    when the monitored loss improved, or at a validation. Late in a training that can be dozens of
    epochs apart, all lost to a kill (results/README.md, session 28). As a `Checkpoint`, Lightning
    runs it after the other callbacks, so the epoch's closed-loop selection is in the file.

    With `keep_every` > 0 every such epoch's file is also kept as `epoch_NNN.ckpt` (NNN = epochs
    done): the selection keeps one checkpoint, and what a net does at untaught positions along its
    training can only be read from the weights it had then (results/README.md, session 44)."""

    def __init__(self, dirpath: Path, keep_every: int = 0) -> None:
        self.path = Path(dirpath) / LAST
        self.keep_every = int(keep_every)

    def on_train_epoch_end(self, trainer, pl_module) -> None:
        if trainer.fast_dev_run or trainer.sanity_checking:
            return
        save_checkpoint(trainer, self.path)
        done = trainer.current_epoch + 1
        if self.keep_every > 0 and done % self.keep_every == 0:
            with io.atomic_path(self.path.with_name(kept_name(done))) as tmp:
                shutil.copyfile(self.path, tmp)


def kept_name(epochs_done: int) -> str:
    """The file `trainer.keep_every_n_epochs` keeps for the weights after `epochs_done` epochs."""
    return f"epoch_{epochs_done:03d}.ckpt"


class RandomState(Callback):
    """Saves the global random states with each checkpoint and sets them back on a resume.

    Tensors and plain numbers only, so that a checkpoint still loads with `weights_only=True`."""

    def state_dict(self) -> dict[str, Any]:
        _, keys, pos, has_gauss, cached = np.random.get_state()
        return {"torch": torch.get_rng_state(), "python": random.getstate(),
                "numpy": {"keys": torch.from_numpy(keys.astype(np.int64)), "pos": int(pos),
                          "has_gauss": int(has_gauss), "cached_gaussian": float(cached)}}

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        torch.set_rng_state(state_dict["torch"])
        version, internal, gauss_next = state_dict["python"]
        random.setstate((version, tuple(internal), gauss_next))
        n = state_dict["numpy"]
        np.random.set_state(("MT19937", n["keys"].numpy().astype(np.uint32), n["pos"], n["has_gauss"],
                             n["cached_gaussian"]))


class FitClock(Callback):
    """The seconds of fitting up to each checkpoint, added up over the segments of a resumed run
    (the time between a segment's last checkpoint and its kill is not counted).

    Two clocks: wall time (`seconds`), which also runs while the process is paused (SIGSTOP) or
    waits for another job's cores, and the process's CPU time over all its threads (`cpu_seconds`),
    which does not, so a paused training can still be told from a slow one. A segment saved before
    the CPU clock existed makes the CPU total unknown (None) rather than short."""

    def __init__(self) -> None:
        self.before = 0.0
        self.before_cpu: Optional[float] = 0.0
        self._start = time.perf_counter()
        self._start_cpu = time.process_time()

    def on_fit_start(self, trainer, pl_module) -> None:
        self._start = time.perf_counter()
        self._start_cpu = time.process_time()

    def seconds(self) -> float:
        return self.before + time.perf_counter() - self._start

    def cpu_seconds(self) -> Optional[float]:
        if self.before_cpu is None:
            return None
        return self.before_cpu + time.process_time() - self._start_cpu

    def state_dict(self) -> dict[str, Any]:
        return {"seconds": self.seconds(), "cpu_seconds": self.cpu_seconds()}

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        self.before = float(state_dict["seconds"])
        cpu = state_dict.get("cpu_seconds")
        self.before_cpu = None if cpu is None else float(cpu)
