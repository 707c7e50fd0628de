"""Where each cached training stands: finished, running now, or stopped part-way.

A 300-epoch pick-and-place training outlasts a working session on a CPU without bfloat16 units,
so it is run in segments: a killed training resumes from its `checkpoints/last.ckpt` (saved every
epoch, with its random state) when its command runs again. This reads that state without building
a net, so a user can see which trainings a multirun left unfinished and how far each one got.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

from .. import io
from . import redraw
from .train import FINAL


@dataclass
class TrainingStatus:
    name: str
    state: str                        # done | running | stopped | started (no epoch saved yet)
    epochs: Optional[int] = None      # epochs done (of the draw now being trained)
    max_epochs: Optional[int] = None  # None where the checkpoint predates the field
    seed: Optional[int] = None
    draw: int = 0                     # selection.redraw: the draw being trained (0 = the configured seed)
    rejected: int = 0                 # draws started over so far
    seconds: Optional[float] = None   # fitting time, added up over the resumed segments (wall)
    cpu_seconds: Optional[float] = None   # the same fitting in CPU time (all threads); pauses add nothing
    best: Optional[tuple[float, int]] = None   # closed-loop selection: best success and its epoch
    error: Optional[str] = None       # why a file could not be read


def is_locked(run_dir: Path) -> bool:
    """Whether a job holds the run's lock now (a training in progress)."""
    from filelock import FileLock, Timeout

    path = Path(str(run_dir) + ".lock")
    if not path.is_file():  # no job has taken it (and acquiring it would write one)
        return False
    lock = FileLock(str(path))
    try:
        lock.acquire(timeout=0)
    except Timeout:
        return True
    lock.release()
    return False


def _best_from(history: list[dict[str, Any]]) -> Optional[tuple[float, int]]:
    chosen = [h for h in history if h.get("selected")]
    return (float(chosen[-1]["success"]), int(chosen[-1]["epoch"])) if chosen else None


def _finished(run_dir: Path, status: TrainingStatus) -> TrainingStatus:
    info = io.read_json(run_dir / "train.json")
    status.epochs = info.get("epochs")
    status.seed = info.get("key", {}).get("seed")
    status.max_epochs = info.get("key", {}).get("trainer", {}).get("max_epochs")
    status.seconds = info.get("seconds")
    status.cpu_seconds = info.get("cpu_seconds")
    status.draw = int((info.get("draws") or {}).get("used", 0))
    status.best = _best_from((info.get("selection") or {}).get("history", []))
    return status


def _partial(last: Path, status: TrainingStatus) -> TrainingStatus:
    import torch

    ckpt = torch.load(last, map_location="cpu", weights_only=True)
    meta = ckpt.get("spanexp", {})
    status.epochs = int(ckpt.get("epoch", -1)) + 1
    status.max_epochs = meta.get("max_epochs")
    status.seed = meta.get("choices", {}).get("seed")
    status.draw = int((meta.get("draw") or {}).get("draw", 0))
    for key, state in ckpt.get("callbacks", {}).items():
        if key == "FitClock":
            status.seconds = round(float(state["seconds"]), 2)
            cpu = state.get("cpu_seconds")
            status.cpu_seconds = None if cpu is None else round(float(cpu), 2)
        elif key.startswith("ClosedLoopSelection"):
            status.best = _best_from(state.get("history", []))
    return status


def training_status(run_dir: Path) -> TrainingStatus:
    """The state of one training folder (`runs/train/<model>-<task>-<key>`)."""
    run_dir = Path(run_dir)
    status = TrainingStatus(run_dir.name, "started", rejected=len(redraw.rejected(run_dir)))
    last = run_dir / "checkpoints" / "last.ckpt"
    try:
        if (run_dir / FINAL).is_file() and (run_dir / "train.json").is_file():
            status.state = "done"
            return _finished(run_dir, status)
        if last.is_file():
            status.state = "stopped"
            _partial(last, status)
    except Exception as err:  # a half-written or foreign file: say so, and go on with the others
        status.error = f"{type(err).__name__}: {err}"
    if status.state != "done" and is_locked(run_dir):  # a finished one's lock is only taken to reuse it
        status.state = "running"
    return status


def trainings(cache_dir: Path) -> list[TrainingStatus]:
    """Every training folder under `cache_dir/train`, newest first."""
    root = Path(cache_dir) / "train"
    if not root.is_dir():
        return []
    dirs = [d for d in root.iterdir() if d.is_dir()]
    return [training_status(d) for d in sorted(dirs, key=lambda d: d.stat().st_mtime, reverse=True)]


def _hours(seconds: Optional[float]) -> str:
    return "-" if seconds is None else f"{seconds / 3600:.2f} h"


def format_table(rows: list[TrainingStatus]) -> str:
    """One line per training, for the terminal."""
    head = ("training", "state", "epochs", "seed", "draw", "fit time", "cpu time", "selection best")
    lines = []
    for r in rows:
        epochs = "-" if r.epochs is None else f"{r.epochs}/{r.max_epochs}" if r.max_epochs else f"{r.epochs}"
        draw = f"{r.draw}" + (f" ({r.rejected} rejected)" if r.rejected else "")
        best = "-" if r.best is None else f"{r.best[0]:.2f} at epoch {r.best[1]}"
        cells = (r.name, r.state, epochs, "-" if r.seed is None else str(r.seed), draw, _hours(r.seconds),
                 _hours(r.cpu_seconds), best)
        lines.append(cells + ((f"unreadable: {r.error}",) if r.error else ()))
    widths = [max(len(str(c[i])) for c in [head, *lines]) for i in range(len(head))]
    out = ["  ".join(str(c).ljust(w) for c, w in zip(head, widths)).rstrip()]
    out += ["  ".join(str(c).ljust(w) for c, w in zip(cells, widths + [0])).rstrip() for cells in lines]
    return "\n".join(out)
