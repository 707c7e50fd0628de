"""The training stage: Lightning fit with checkpoints (last + best), resumable, cached."""
from __future__ import annotations

import os
import random
import shutil
import sys
from pathlib import Path
from typing import Any, Optional

import numpy as np
import torch
from filelock import FileLock
from omegaconf import DictConfig

from .. import io
from ..data import dataset as ds
from ..data.datamodule import EpisodeDataModule
from ..eval.rollout import OBJECTS
from ..models.registry import build_module
from .selection import SELECTED, SELECTED_RAW, ClosedLoopSelection
from . import console, provenance, redraw, specs, tracking

FINAL = "model.ckpt"


def _atomic_checkpoint_class():
    from lightning.pytorch.callbacks import ModelCheckpoint

    class AtomicModelCheckpoint(ModelCheckpoint):
        """Lightning writes checkpoints in place; a kill mid-write would leave a truncated
        last.ckpt that breaks the resume. Write beside it, then rename."""

        def _save_checkpoint(self, trainer, filepath: str) -> None:
            tmp = f"{filepath}.tmp"
            trainer.save_checkpoint(tmp, self.save_weights_only)
            if trainer.is_global_zero:
                os.replace(tmp, filepath)
            self._last_global_step_saved = trainer.global_step
            self._last_checkpoint_saved = filepath
            if trainer.is_global_zero:
                for logger in trainer.loggers:
                    logger.after_save_checkpoint(self)

    return AtomicModelCheckpoint


def build_datamodule(cfg: DictConfig, dataset: ds.Dataset, seed: Optional[int] = None,
                     bounds: Optional[np.ndarray] = None) -> EpisodeDataModule:
    return EpisodeDataModule(str(dataset.root), batch_size=int(cfg.data.batch_size),
                             val_episodes=int(cfg.data.val_episodes), seed=int(cfg.seed if seed is None else seed),
                             num_workers=int(cfg.data.num_workers), augmentation=specs.plain(cfg.augmentation),
                             expect_joint_dim=int(cfg.task.joint_dim), expect_task=str(cfg.task.name), bounds=bounds)


def choices(cfg: DictConfig) -> dict[str, Any]:
    return {"model": cfg.model.name, "task": cfg.task.name, "situation": cfg.situation.name,
            "train_situation": cfg[specs.demo_situation_key(cfg)].name,
            "alpha": float(cfg.model.get("alpha", 0.0)), "seed": int(cfg.seed)}


def train(cfg: DictConfig, dataset: ds.Dataset, run_dir: Path, key: dict, progress: bool = True) -> Path:
    run_dir.mkdir(parents=True, exist_ok=True)
    final = run_dir / FINAL
    with FileLock(str(run_dir) + ".lock"):
        _check_same_training(run_dir, key)
        if final.is_file():
            _note_other_machine(cfg, _verify(final, run_dir), run_dir)
            _note_nothing_kept(cfg, run_dir)
            return final
        torch.set_num_threads(_threads(cfg))
        rule = _redraw_rule(cfg)
        init = specs.init_checkpoint(cfg)
        rejected = redraw.rejected(run_dir)
        seconds, cpu_seconds, resumed = 0.0, 0.0, []
        while True:
            draw = len(rejected)
            seed = redraw.draw_seed(int(cfg.seed), draw)
            last_draw = rule is None or draw + 1 >= rule.max_draws
            trainer, module, selection, clock = _fit(cfg, dataset, run_dir, key, progress, draw, seed,
                                                     last_draw, rule, resumed, init)
            fit_seconds, fit_cpu = clock.seconds(), clock.cpu_seconds()
            seconds += fit_seconds
            cpu_seconds = None if cpu_seconds is None or fit_cpu is None else cpu_seconds + fit_cpu
            if selection is None or selection.rejected is None:
                break
            print(f"[spanexp] draw {draw} (seed {seed}): the attention points miss {selection.rejected} (px, "
                  f"limit {rule.max_px}) at epoch {selection.rejected_epoch}; starting draw {draw + 1}", file=sys.stderr)
            rejected = redraw.reject(run_dir, {"draw": draw, "seed": seed,
                                               "epoch": selection.rejected_epoch, "missed_px": selection.rejected,
                                               "seconds": round(fit_seconds, 2), "history": selection.history},
                                     [run_dir / "checkpoints", run_dir / "csv", selection.path,
                                      selection.path.with_name(SELECTED_RAW)])
        chosen = "last"
        with io.atomic_path(final) as tmp:
            if selection is not None and selection.path.is_file():
                shutil.copyfile(selection.path, tmp)
                chosen = f"selected (closed-loop success {selection.best[0]:.2f})"
            else:
                with module.averaged():
                    trainer.save_checkpoint(tmp, weights_only=False)
        metrics = {k: float(v) for k, v in trainer.callback_metrics.items()}
        from ..models.registry import load_trained
        from .figures import training_figures

        figures = training_figures(load_trained(str(final))[0], dataset, run_dir)
        info = {"figures": figures, "sha256": io.sha256_file(final),
                "command": f"spanexp-train {' '.join(provenance.overrides())}",
                "key": key, "seconds": round(seconds, 2),
                "cpu_seconds": None if cpu_seconds is None else round(cpu_seconds, 2), "resumed": resumed,
                "segments": module.spanexp_meta["segments"], "metrics": metrics,
                "machine": {**provenance.machine(), "threads": torch.get_num_threads()},
                "epochs": trainer.current_epoch,
                "checkpoint": str(final), "chosen": chosen,
                "selection": selection.summary() if selection is not None else None}
        if rule is not None:
            info["draws"] = {"used": draw, "seed": seed, "rejected": rejected}
        io.write_json(run_dir / "train.json", info)
        return final


def initial_weights(cfg: DictConfig, init_seed: int) -> dict[str, torch.Tensor]:
    """The weights a module of `cfg.model` starts from under `init_seed`, drawn without touching the
    random state the rest of the training reads: `init_seed` changes the initial weights alone, so a
    seed's miss can be split between its initial weights and its batches, augmentation and selection."""
    py, npy = random.getstate(), np.random.get_state()
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(init_seed)
        random.seed(init_seed)
        np.random.seed(init_seed)
        weights = build_module(specs.plain(cfg.model)).state_dict()
    random.setstate(py)
    np.random.set_state(npy)
    return weights


def _fit(cfg: DictConfig, dataset: ds.Dataset, run_dir: Path, key: dict, progress: bool, draw: int, seed: int,
         last_draw: bool, rule: Optional[redraw.RedrawRule], resumed: list, init: Optional[dict[str, Any]]):
    """One draw: seed, build, fit (resuming this draw's last.ckpt if there is one). `init` is
    `specs.init_checkpoint(cfg)`, loaded once for all draws.

    A resume is appended to `resumed` with the epochs its checkpoint had done; the returned
    FitClock includes the earlier segments' fitting up to their last checkpoint."""
    import lightning as L

    from .resume import LAST, FitClock, LastEveryEpoch, RandomState

    console.quiet_lightning()
    ModelCheckpoint = _atomic_checkpoint_class()
    L.seed_everything(seed, workers=True, verbose=False)
    module = build_module(specs.plain(cfg.model))
    init_seed = specs.init_seed(cfg)
    if init_seed is not None:
        module.load_state_dict(initial_weights(cfg, init_seed))
    dm = build_datamodule(cfg, dataset, seed, bounds=init["bounds"] if init else None)
    dm.setup("fit")
    if init:  # fine-tuning: the start's weights, and its joint scale, so that they mean what they meant
        module.net.load_state_dict(init["net"])
    module.set_bounds(dm.bounds)
    module.spanexp_meta = {"model": specs.plain(cfg.model), "task": specs.plain(cfg.task),
                           "dataset": str(dataset.root), "dataset_key": dataset.manifest["key"],
                           "train_key": io.config_hash(key), "choices": choices(cfg),
                           "train_episodes": dm.train_indices, "max_epochs": int(cfg.trainer.max_epochs),
                           "precision": specs.train_precision(cfg)}
    if init:
        module.spanexp_meta["init_ckpt"] = {"path": init["path"], "sha256": init["sha256"]}
    if rule is not None:
        module.spanexp_meta["draw"] = {"draw": draw, "seed": seed}
    ckpt_dir = run_dir / "checkpoints"
    monitor = "val/loss" if dm.val_indices else "train/loss"
    # Without validation data the checkpoint must be taken at the end of each training epoch
    # (Lightning would otherwise wait for a validation loop that never runs).
    best = ModelCheckpoint(dirpath=ckpt_dir, filename="best", monitor=monitor, mode="min", save_top_k=1,
                           enable_version_counter=False, save_on_train_epoch_end=not dm.val_indices)
    clock = FitClock()
    callbacks = [best, LastEveryEpoch(ckpt_dir, _keep_every(cfg)), RandomState(), clock]
    selection = _selection(cfg, run_dir, rule, last_draw)
    if selection is not None:
        callbacks.append(selection)
    logger = tracking.make_logger(cfg, run_dir, run_dir.name, choices(cfg), group=cfg.get("sweep_name"))
    if logger:
        logger.log_hyperparams({**choices(cfg), "sweep": cfg.get("sweep_name"), **({"draw": draw} if draw else {})})
    tc = cfg.trainer
    trainer = L.Trainer(
        default_root_dir=str(run_dir), accelerator="cpu", devices=1, max_epochs=int(tc.max_epochs),
        precision=specs.train_precision(cfg), gradient_clip_val=tc.gradient_clip_val, logger=logger,
        log_every_n_steps=int(tc.log_every_n_steps), check_val_every_n_epoch=int(tc.check_val_every_n_epoch),
        enable_progress_bar=bool(tc.enable_progress_bar) and progress, deterministic=bool(tc.deterministic),
        callbacks=callbacks, enable_model_summary=False, num_sanity_val_steps=0,
    )
    last = ckpt_dir / LAST
    resume = str(last) if last.is_file() else None
    done, earlier = 0, []
    if resume:
        saved = torch.load(last, map_location="cpu", weights_only=True)
        done, earlier = int(saved.get("epoch", -1)) + 1, list(saved.get("spanexp", {}).get("segments", []))
        resumed.append({"draw": draw, "epochs_done": done})
        print(f"[spanexp] resuming training from {last} ({done} epochs done)", file=sys.stderr)
    module.spanexp_meta["segments"] = [*earlier, _segment(draw, done)]
    try:
        trainer.fit(module, datamodule=dm, ckpt_path=resume)
    finally:
        tracking.finish(logger)
    return trainer, module, selection, clock


def _threads(cfg: DictConfig) -> int:
    return int(cfg.trainer.get("threads", 2))


def _keep_every(cfg: DictConfig) -> int:
    return int(cfg.trainer.get("keep_every_n_epochs") or 0)


def _note_nothing_kept(cfg: DictConfig, run_dir: Path) -> None:
    """`trainer.keep_every_n_epochs` is not part of the key (the weights are the same either way), so a
    finished training comes back from the cache as it was: say so when it kept no epoch checkpoints."""
    from .resume import kept_name

    every = _keep_every(cfg)
    if every > 0 and not (run_dir / "checkpoints" / kept_name(every)).is_file():
        print(f"[spanexp] trainer.keep_every_n_epochs={every}: {run_dir} is returned from the cache and has no "
              f"{kept_name(every)} (epoch checkpoints are kept only while a training runs); rm -r {run_dir} and "
              f"run the command again to train it with them", file=sys.stderr)


def _check_same_training(run_dir: Path, key: dict) -> None:
    """A run folder holds one training. The cache names its folders by the key, but a `run_dir`
    given by hand may hold another config's: finished, it used to come back as this one's;
    part-way, it was resumed under this config, one training made of two."""
    from .resume import LAST

    info_path, last = run_dir / "train.json", run_dir / "checkpoints" / LAST
    saved, have = None, None
    if info_path.is_file():
        saved = io.read_json(info_path).get("key")
        have = io.config_hash(saved) if saved is not None else None
    elif last.is_file():
        have = torch.load(last, map_location="cpu", weights_only=True).get("spanexp", {}).get("train_key")
    want = io.config_hash(key)
    if have is None or have == want:
        return
    differ = _differences(saved, io.as_read_back(key)) if saved is not None else []
    what = f"; differs in {', '.join(differ[:6])}" if differ else ""
    raise specs.ConfigError(f"run_dir={run_dir} holds a training of another config (key {have}, here {want}{what}): "
                            f"give another run_dir, or remove {run_dir} to train there")


def _differences(a: Any, b: Any, prefix: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        return [d for k in sorted(set(a) | set(b), key=str)
                for d in _differences(a.get(k), b.get(k), f"{prefix}.{k}" if prefix else str(k))]
    return [] if a == b else [f"{prefix or 'key'} ({a!r} there, {b!r} here)"]


def _verify(final: Path, run_dir: Path) -> dict:
    """A cached checkpoint must match the checksum recorded when it was written; returns its train.json."""
    info_path = run_dir / "train.json"
    info = io.read_json(info_path) if info_path.is_file() else {}
    if info.get("sha256") and io.sha256_file(final) != info["sha256"]:
        raise io.CorruptArtefact(f"{final}: checksum differs from {info_path} (altered or truncated). Rebuild it: "
                                 f"rm -r {run_dir} and re-run {info.get('command', 'spanexp-train')}")
    return info


def _segment(draw: int, from_epoch: int) -> dict[str, Any]:
    """Where one process's part of a training ran: a resume at another thread count, CPU or commit
    trains other bits than one run straight through, so each part is kept in the checkpoint."""
    return {"draw": draw, "from_epoch": from_epoch, "threads": torch.get_num_threads(),
            "cpu": provenance.machine()["cpu"], "commit": provenance.git_commit()["commit"]}


def _note_other_machine(cfg: DictConfig, info: dict, run_dir: Path) -> None:
    """Say so when the cached training was made at another thread count or on another CPU.

    Neither is part of the key (the config is the same), but either gives other bits, so a
    user who expected to retrain here learns that the weights came from elsewhere."""
    made = info.get("machine")
    if not made:
        return
    here = {"cpu": provenance.machine()["cpu"], "threads": _threads(cfg)}
    differ = [f"{k} {made.get(k)!r} (here {v!r})" for k, v in here.items() if made.get(k) != v]
    if differ:
        print(f"[spanexp] using the cached training {run_dir}, made with {', '.join(differ)}: the same config, "
              f"so it is reused; retraining here would give other bits (rm -r {run_dir} to retrain)", file=sys.stderr)


def _selection_on(cfg: DictConfig) -> bool:
    sel = cfg.get("selection")
    return sel is not None and int(sel.every_n_epochs) > 0 and int(sel.trials_per_position) > 0


def _redraw_rule(cfg: DictConfig) -> Optional[redraw.RedrawRule]:
    if not _selection_on(cfg):
        return None
    sel = cfg.selection
    available = OBJECTS if specs.task_spec(cfg.task).with_sheet else OBJECTS[:2]
    return redraw.rule(specs.redraw_settings(cfg), available, int(sel.every_n_epochs), int(sel.start_epoch))


def _selection(cfg: DictConfig, run_dir: Path, rule: Optional[redraw.RedrawRule] = None, last_draw: bool = True):
    if not _selection_on(cfg):
        return None
    sel = cfg.selection
    raw = sel.get("raw_rollouts", True)
    if not isinstance(raw, bool):
        raise ValueError(f"selection.raw_rollouts={raw!r}: give true (also roll out the raw weights beside the "
                         "average) or false (skip them)")
    return ClosedLoopSelection(
        specs.task_spec(cfg.task), specs.situation(cfg[specs.demo_situation_key(cfg)]), [s.label for s in specs.positions(cfg.task.taught, "task.taught")],
        run_dir / SELECTED, every_n_epochs=int(sel.every_n_epochs), start_epoch=int(sel.start_epoch),
        trials_per_position=int(sel.trials_per_position), seed=int(sel.seed), raw_rollouts=raw,
        redraw=rule, last_draw=last_draw, **specs.selection_rollout(cfg))
