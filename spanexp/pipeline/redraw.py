"""Start a training over when its attention points miss an object the task needs.

Every pick-and-place training that failed (closed-loop success 5-10%, against 34-64% for the
others) had no attention point on the place sheet at the start of its rollouts (17.7-19.2 px
from the nearest point, against 2.1-4.8 px for every working training); which objects get a
point is settled early in training, so the selection's first checks show it (results/README.md,
session 16). This rule is our choice (the paper trains once): at `epoch`, a draw whose points
miss any of `objects` by more than `max_px` is stopped and the training starts again from a new
draw (initial weights and shuffling from a seed derived from the configured one). Draw 0 uses
the configured seed itself, so a training that passes the check is the training it always was.
The last allowed draw is trained to the end whatever it shows, and says so. With `until_epoch` the
check is made again at every selection check up to that epoch: a picking draw can keep its block point
to epoch 70 and lose it by epoch 90 (results/README.md, session 52), which a check at `epoch` alone
cannot see. A draw stopped late costs more; `until_epoch` bounds how late.

`objects` left unset (null) means the task's `attention_objects` for a model with a point loss (SPAN with
alpha > 0) and none for the others: only g_f ties points to objects. Without it the points need not sit on
the block, and a rule at 10 px would stop good baselines (picking's Softmax + LSTM at 10.4 px, DSAE + LSTM at
9.8-9.95 px, alpha = 0 at 12.7 px; results/README.md, session 53). A list names the objects for any model.
"""
from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from .. import io

DRAWS = "draws.json"  # the draws rejected so far, so that a killed training resumes the right draw


@dataclass(frozen=True)
class RedrawRule:
    objects: tuple[str, ...]
    max_px: float
    epoch: int
    max_draws: int
    until_epoch: Optional[int] = None

    def checks(self, epoch: int) -> bool:
        """Whether the selection check at `epoch` (a due one) is also a redraw check."""
        if self.until_epoch is None:
            return epoch == self.epoch
        return self.epoch <= epoch <= self.until_epoch

    def missed(self, start_points: Mapping[str, float]) -> dict[str, float]:
        """The required objects whose nearest attention point is further than max_px."""
        return {n: float(start_points[n]) for n in self.objects if float(start_points[n]) > self.max_px}


def objects(chosen: Optional[Sequence[str]], task_objects: Optional[Sequence[str]], point_loss: float) -> list[str]:
    """The objects the rule checks: `chosen` where given, else the task's for a model with a point loss
    (`settings` makes them strings)."""
    if chosen is not None:
        return list(chosen)
    return list(task_objects or ()) if float(point_loss) > 0 else []


def settings(cfg: Optional[Mapping[str, Any]]) -> Optional[dict[str, Any]]:
    """`selection.redraw` with its defaults filled in, or None when it names no objects (off). This is
    also what enters the training key: nothing when off, so those keys stay as they were."""
    if not cfg or not cfg.get("objects"):
        return None
    s = {"objects": [str(o) for o in cfg["objects"]], "max_px": float(cfg.get("max_px", 10.0)),
         "epoch": int(cfg.get("epoch", 20)), "max_draws": int(cfg.get("max_draws", 6))}
    if cfg.get("until_epoch") is not None:  # only when set, so that the keys made before it stay as they were
        s["until_epoch"] = int(cfg["until_epoch"])
    return s


def rule(cfg: Optional[Mapping[str, Any]], available: Sequence[str], every_n_epochs: int,
         start_epoch: int) -> Optional[RedrawRule]:
    """The rule from `selection.redraw`, checked, or None when it is off."""
    s = settings(cfg)
    if s is None:
        return None
    unknown = [o for o in s["objects"] if o not in available]
    if unknown:
        raise ValueError(f"selection.redraw.objects={s['objects']}: {unknown} not among this task's objects "
                         f"{list(available)}; name some of those, or [] to turn the redraw off")
    if s["max_px"] <= 0:
        raise ValueError(f"selection.redraw.max_px={s['max_px']}: give a distance in pixels > 0")
    epoch = s["epoch"]
    if every_n_epochs <= 0 or epoch < start_epoch or epoch % every_n_epochs:
        raise ValueError(f"selection.redraw.epoch={epoch} is not a selection check (checks at epochs >= "
                         f"selection.start_epoch={start_epoch}, every selection.every_n_epochs={every_n_epochs}); "
                         f"pick one of those epochs")
    if s["max_draws"] < 1:
        raise ValueError(f"selection.redraw.max_draws={s['max_draws']}: give 1 or more (1 = never start over)")
    until = s.get("until_epoch")
    if until is not None and until < epoch:
        raise ValueError(f"selection.redraw.until_epoch={until} is before selection.redraw.epoch={epoch}; give an "
                         f"epoch >= {epoch}, or null to check at epoch {epoch} only")
    return RedrawRule(tuple(s["objects"]), s["max_px"], epoch, s["max_draws"], until)


def draw_seed(seed: int, draw: int) -> int:
    """Draw 0 is the configured seed; later draws a seed derived from it (no collision with small seeds)."""
    if draw == 0:
        return int(seed)
    return int(np.random.SeedSequence([int(seed), draw]).generate_state(1)[0] % (2 ** 31))


def rejected(run_dir: Path) -> list[dict[str, Any]]:
    path = Path(run_dir) / DRAWS
    return list(io.read_json(path)["rejected"]) if path.is_file() else []


def reject(run_dir: Path, entry: dict[str, Any], stale: Sequence[Path]) -> list[dict[str, Any]]:
    """Drop the rejected draw's files, then record it. In that order: a kill in between leaves the
    draw to be trained again from its seed and rejected again, never a resume of a rejected draw."""
    for path in stale:
        if path.is_dir():
            shutil.rmtree(path)
        elif path.exists():
            path.unlink()
    done = [*rejected(run_dir), entry]
    io.write_json(Path(run_dir) / DRAWS, {"rejected": done})
    return done
