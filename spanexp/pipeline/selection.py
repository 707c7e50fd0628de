"""Checkpoint selection by closed-loop success at the taught positions.

Teacher-forced validation loss does not predict rollout success and success swings between
checkpoints (DESIGN.md sec. 9), so every N epochs this callback rolls the current weights out
at the *taught* positions with its own seeds (never untaught positions, never evaluation
seeds) and keeps the best checkpoint by success, ties broken by lower training loss.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any, Optional

import numpy as np
from lightning.pytorch.callbacks import Callback

from ..eval.rollout import run_trial
from ..sim import layout
from ..sim.situation import Situation
from ..sim.tasks import TaskSpec, Trial
from .redraw import RedrawRule
from .resume import save_checkpoint

SELECTED = "selected.ckpt"
SELECTED_RAW = "selected_raw.ckpt"  # with a weight average: the best checkpoint of the raw (not averaged) weights


class ClosedLoopSelection(Callback):
    def __init__(self, task: TaskSpec, situation: Situation, taught: list[str], path: Path, every_n_epochs: int = 10,
                 start_epoch: int = 20, trials_per_position: int = 2, seed: int = 50000, input_mix: float = 1.0,
                 precision: str = "auto", raw_rollouts: bool = True, redraw: Optional[RedrawRule] = None,
                 last_draw: bool = True):
        self.task, self.situation, self.path = task, situation, Path(path)
        slots = layout.resolve_all(taught)
        self.trials = [Trial(b, p) for b in slots for p in (slots if task.with_sheet else [None])
                       for _ in range(trials_per_position)]
        self.every, self.start, self.seed = every_n_epochs, start_epoch, seed
        self.input_mix, self.precision, self.raw_rollouts = input_mix, precision, raw_rollouts
        self.best: Optional[tuple[float, float]] = None
        self.best_raw: Optional[tuple[float, float]] = None
        self.history: list[dict[str, Any]] = []
        self.seconds = 0.0
        self.redraw, self.last_draw = redraw, last_draw
        self.rejected: Optional[dict[str, float]] = None  # the objects a rejected draw's points missed
        self.rejected_epoch: Optional[int] = None
        self._env = None

    def _due(self, epoch: int) -> bool:
        return self.every > 0 and bool(self.trials) and epoch >= self.start and epoch % self.every == 0

    def on_train_epoch_end(self, trainer, pl_module) -> None:
        epoch = trainer.current_epoch + 1
        if not self._due(epoch) or getattr(pl_module.net, "stage", 0) == 1:
            return
        start = time.perf_counter()
        loss = float(trainer.callback_metrics.get("train/loss", float("nan")))
        # With a weight average the raw weights are rolled out too, so a user sees what the average buys.
        raw = self._select_raw(trainer, pl_module, loss) if pl_module.has_average and self.raw_rollouts else None
        with pl_module.averaged():
            success, points = self.rollouts(pl_module)
            self.history.append({"epoch": epoch, "success": success, "train_loss": loss})
            if points:
                self.history[-1]["start_nearest_point_px"] = points
            if raw is not None:
                self.history[-1]["success_raw"] = raw[0]
                if raw[1]:
                    self.history[-1]["start_nearest_point_px_raw"] = raw[1]
            pl_module.log("select/success", success, on_epoch=True)
            score = (success, -loss)
            if not pl_module.selectable(epoch):  # before model.average_from_epoch: the raw weights' check
                self.history[-1]["before_average"] = True
                if self.raw_rollouts:
                    self._keep_raw(trainer, score)
            elif self.best is None or score > self.best:
                self.best = score
                save_checkpoint(trainer, self.path)
                self.history[-1]["selected"] = True
        self.seconds += time.perf_counter() - start
        if self.redraw is not None and self.redraw.checks(epoch):
            self._check_points(trainer, points, epoch)

    def on_train_start(self, trainer, pl_module) -> None:
        # A resume of a draw stopped at its check but killed before it was recorded as rejected: stop it again.
        if self.redraw is None or self.last_draw:
            return
        for h in self.history:
            verdict = h.get("redraw")
            if self.redraw.checks(h["epoch"]) and isinstance(verdict, dict) and verdict.get("missed"):
                self.rejected, self.rejected_epoch = dict(verdict["missed"]), h["epoch"]
                trainer.should_stop = True
                return

    def _check_points(self, trainer, points: dict[str, float], epoch: int) -> None:
        if not points:  # a net without attention points (MRAE): nothing to check
            self.history[-1]["redraw"] = "no attention points"
            return
        missed = self.redraw.missed(points)
        self.history[-1]["redraw"] = {"missed": missed, "max_px": self.redraw.max_px}
        if missed and not self.last_draw:
            self.rejected, self.rejected_epoch = missed, epoch
            trainer.should_stop = True
        elif missed:
            print(f"[spanexp] the attention points miss {missed} (px, limit {self.redraw.max_px}) at epoch "
                  f"{epoch} in the last allowed draw: trained to the end anyway", file=sys.stderr)

    def _select_raw(self, trainer, pl_module, loss: float) -> tuple[float, dict[str, float]]:
        success, points = self.rollouts(pl_module)
        self._keep_raw(trainer, (success, -loss))
        return success, points

    def _keep_raw(self, trainer, score: tuple[float, float]) -> None:
        if self.best_raw is None or score > self.best_raw:
            self.best_raw = score
            save_checkpoint(trainer, self.path.with_name(SELECTED_RAW))

    def rollouts(self, pl_module) -> tuple[float, dict[str, float]]:
        """Closed-loop success over the taught trials, and, for a net with attention points, each task
        object's mean distance to its nearest point at the start of the trials (eval/attention.py):
        a draw whose points never reach the sheet fails (results/README.md, session 16)."""
        from ..policy.model_policy import ModelPolicy
        from ..sim.env import make_env

        if self._env is None:
            self._env = make_env(self.task, self.situation)
        was_training = pl_module.training
        policy = ModelPolicy(pl_module, input_mix=self.input_mix, precision=self.precision)
        to_px = getattr(pl_module.net, "points_to_pixels", None)
        ok, starts = 0, []
        for i, trial in enumerate(self.trials):
            seed = int(np.random.SeedSequence([self.seed, i]).generate_state(1)[0])
            res = run_trial(self._env, policy, trial, seed, points_to_px=to_px)
            ok += res.success
            if res.attention and "start_nearest_point_px" in res.attention:
                starts.append(res.attention["start_nearest_point_px"])
        pl_module.train(was_training)
        points = {n: round(float(np.mean([s[n] for s in starts])), 3) for n in starts[0]} if starts else {}
        return ok / len(self.trials), points

    def state_dict(self) -> dict[str, Any]:
        state = {"best": list(self.best) if self.best else None, "history": self.history, "seconds": self.seconds}
        if self.best_raw is not None:
            state["best_raw"] = list(self.best_raw)
        return state

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.best = tuple(state["best"]) if state.get("best") else None
        self.best_raw = tuple(state["best_raw"]) if state.get("best_raw") else None
        self.history = list(state.get("history", []))
        self.seconds = float(state.get("seconds", 0.0))

    def summary(self) -> dict[str, Any]:
        summary = {"history": self.history, "best": list(self.best) if self.best else None,
                   "seconds": round(self.seconds, 2), "trials_per_check": len(self.trials)}
        if self.best_raw is not None:
            summary["best_raw"] = list(self.best_raw)
        return summary
