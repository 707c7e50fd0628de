"""The job's stages (collect -> train -> eval), each cached by a hash of what determines it."""
from __future__ import annotations

import copy
import sys
from pathlib import Path

from omegaconf import DictConfig, open_dict

from .. import io
from ..data import dataset as ds
from ..data import preview
from ..data.collect import collect
from . import provenance, redraw, specs


def dataset_dir(cfg: DictConfig, spec=None) -> Path:
    """Where the demos of this config live: `data_dir/<task>-<situation>-s<seed>-<hash>`."""
    if cfg.get("dataset_dir"):
        return Path(cfg.dataset_dir)
    spec = spec or specs.collect_spec(cfg)
    name = f"{spec.task.name}-{spec.situation.name}-s{spec.seed}-{io.config_hash(spec.key())}"
    return Path(cfg.paths.data_dir) / name


# Overrides that shape the demos and compose alike under spanexp-collect (the task's demos, the expert).
_DEMO_OVERRIDES = ("task.", "expert.", "expert=")


def collect_command(cfg: DictConfig, root: Path) -> str:
    """The spanexp-collect command that records these demos, for the manifest and for error messages:
    with the run's task and expert overrides, so that it records the same dataset (ghosts and all)."""
    key = specs.demo_situation_key(cfg)
    sit = cfg[key].name
    extra = []
    for o in provenance.overrides():
        bare = o.lstrip("+~")
        if bare.startswith(_DEMO_OVERRIDES):
            extra.append(o)
        elif bare.startswith(f"{key}."):  # a field of the demos' situation: spanexp-collect calls it `situation`
            extra.append(o.replace(f"{key}.", "situation.", 1))
    return " ".join([f"spanexp-collect task={cfg.task.name} situation={sit} seed={specs.data_seed(cfg)}", *extra,
                     f"dataset_dir={root}"])


def collect_stage(cfg: DictConfig, progress: bool = True, record: bool = False) -> ds.Dataset:
    """Collect the demos (or find them cached) and write the preview next to them.

    A `dataset_dir` given by hand names data to read (a robot's episodes imported from EIPL's
    layout, say): only `spanexp-collect` (`record=True`) starts a simulated collection in one
    that holds none, so a mistyped path fails instead of filling itself with picking demos."""
    spec = specs.collect_spec(cfg)
    root = dataset_dir(cfg, spec)
    if cfg.get("dataset_dir") and not record and not ds.is_complete(root) and not any(root.glob("episode_*.npz")):
        raise specs.ConfigError(f"dataset_dir={root} holds no dataset (no {ds.MANIFEST}): point it at a folder written "
                                "by spanexp-collect or `python -m spanexp.data.eipl import`, or record the simulated "
                                f"demos there first: {collect_command(cfg, root)}")
    if root.exists() and not ds.is_complete(root):
        print(f"[spanexp] resuming unfinished collection in {root}", file=sys.stderr)
    dataset = collect(spec, root, n_workers=int(cfg.get("n_workers", 1)), command=collect_command(cfg, root),
                      progress=progress)
    if cfg.get("preview", True) and not (root / "preview.mp4").is_file():
        preview.write_preview(dataset)
    return dataset


# --- training -------------------------------------------------------------------------------
TRAIN_FORMAT = "spanexp-train/1"


def train_key(cfg: DictConfig, dataset: ds.Dataset) -> dict:
    """Everything that determines the weights (not the logger, not the progress bar)."""
    trainer = {k: v for k, v in specs.plain(cfg.trainer).items() if k not in ("enable_progress_bar", "threads",
                                                                             "log_every_n_steps",
                                                                             "keep_every_n_epochs")}
    trainer["precision"] = specs.train_precision(cfg)  # auto: what this CPU runs, so bf16 keys stay as they were
    selection = specs.plain(cfg.get("selection")) or {}
    selection.pop("raw_rollouts", None)  # a diagnostic beside the selection: it changes neither weights nor choice
    selection.pop("redraw", None)
    rule = redraw.settings(specs.redraw_settings(cfg))
    if rule is not None and selection.get("every_n_epochs", 0) > 0:  # off: the keys of trainings made before it
        selection["redraw"] = rule
    if selection.get("every_n_epochs", 0) > 0:  # selection rolls out like evaluation does
        selection = dict(selection, **specs.selection_rollout(cfg))
    model = specs.plain(cfg.model)
    for name in ("ema_decay", "average_from_epoch", "weight_decay"):
        if not model.get(name):  # off: the key of trainings made before the option existed
            model.pop(name, None)
    augmentation = specs.plain(cfg.augmentation)
    for name, also in (("patches", ()), ("decoys", ("decoy_rgb",)), ("shift", ())):
        if _off(augmentation.get(name)):  # off: the key of trainings made before the option existed
            for k in (name, *also):
                augmentation.pop(k, None)
    key = {"format": TRAIN_FORMAT, "dataset": dataset.manifest["key"], "model": model,
           "data": specs.plain(cfg.data), "augmentation": augmentation, "trainer": trainer,
           "selection": selection, "seed": cfg.seed}
    if cfg.get("init_ckpt") is not None:  # absent when off: the key of trainings made before the option existed
        key["init_ckpt_sha256"] = io.sha256_file(Path(str(cfg.init_ckpt)).expanduser())
    init_seed = specs.init_seed(cfg)
    if init_seed is not None:  # likewise
        key["init_seed"] = init_seed
    return key


def _off(value) -> bool:
    """An option at its off value: 0, null, or a per-axis list of zeros (augmentation.shift=[0,0])."""
    return not value or (isinstance(value, (list, tuple)) and not any(value))


def train_dir(cfg: DictConfig, dataset: ds.Dataset) -> Path:
    if cfg.get("run_dir"):
        return Path(cfg.run_dir)
    key = train_key(cfg, dataset)
    return Path(cfg.paths.cache_dir) / "train" / f"{cfg.model.name}-{cfg.task.name}-{io.config_hash(key)}"


def train_stage(cfg: DictConfig, progress: bool = True) -> Path:
    """Train (or find cached, or resume) the model; returns the final checkpoint's path."""
    specs.validate_model(cfg)
    specs.validate_trainer(cfg)
    from .train import train  # Lightning (~4 s): after the checks, so that a bad value fails at once

    dataset = collect_stage(cfg, progress=progress)
    specs.dataset_fits(cfg, dataset)
    return train(cfg, dataset, train_dir(cfg, dataset), train_key(cfg, dataset), progress=progress)


# --- evaluation -----------------------------------------------------------------------------
def checkpoint_for(cfg: DictConfig, progress: bool = True) -> tuple[Path | None, dict]:
    """The checkpoint to evaluate: ckpt_path, or the cached one of this config (trained first)."""
    import time as _time

    if str(cfg.policy) != "model":
        return None, {}
    if cfg.get("ckpt_path"):
        path = Path(cfg.ckpt_path)
        if path.is_dir():
            hint = f": did you mean ckpt_path={path / 'model.ckpt'}?" if (path / "model.ckpt").is_file() else ""
            raise FileNotFoundError(f"ckpt_path={path} is a folder, not a checkpoint file{hint}")
        if not path.is_file():
            raise FileNotFoundError(f"ckpt_path={path} does not exist: give a checkpoint written by spanexp-train "
                                    "(<run dir>/model.ckpt), or leave ckpt_path unset to train one")
        return path, {}
    start = _time.perf_counter()
    ckpt = train_stage(cfg, progress=progress)
    train_json = ckpt.parent / "train.json"
    info = io.read_json(train_json) if train_json.is_file() else {}
    return ckpt, {"timings": {"train_stage_seconds": round(_time.perf_counter() - start, 2),
                              "train_seconds": info.get("seconds")},
                  "train": {"dir": str(ckpt.parent), "metrics": info.get("metrics"), "epochs": info.get("epochs"),
                            "selection": info.get("selection")}}


def pool_stage(cfg: DictConfig, progress: bool = True) -> list[Path]:
    """eval.pool_seeds: this job's training run at each of these seeds too (its own demos and
    initial weights, cached like any training), the nets then evaluated as one policy with the
    job's own (eval.ensemble, which gets them first). Why: three trainings that miss at different
    carries, pooled, set more blocks on the sheet than any one of them (results/README.md,
    session 49). Returns the added checkpoints; cfg.eval.ensemble is extended in place, so the
    evaluation key holds their hashes."""
    paths = []
    for seed in specs.pool_seeds(cfg):
        other = copy.deepcopy(cfg)
        with open_dict(other):
            other.seed = seed
        paths.append(train_stage(other, progress=progress))
    if paths:
        with open_dict(cfg):
            cfg.eval.ensemble = [str(p) for p in paths] + list(cfg.eval.get("ensemble") or [])
    return paths


def eval_dir(cfg: DictConfig, ckpt: Path | None) -> Path:
    if cfg.get("eval_dir"):
        return Path(cfg.eval_dir)
    from .evaluate import eval_key

    who = cfg.model.name if str(cfg.policy) == "model" else str(cfg.policy)
    name = f"{who}-{cfg.task.name}-{cfg.situation.name}-{io.config_hash(eval_key(cfg, ckpt))}"
    return Path(cfg.paths.cache_dir) / "eval" / name


def eval_stage(cfg: DictConfig, progress: bool = True) -> tuple[dict, Path]:
    """Evaluate (cached by checkpoint hash + protocol + situation); returns result and its path."""
    from .evaluate import RESULT, eval_protocol, evaluate

    specs.situation(cfg.situation)  # validate everything before any work
    eval_protocol(cfg)
    specs.validate_eval(cfg)
    if str(cfg.policy) == "model":
        specs.validate_model(cfg)
    ckpt, extra = checkpoint_for(cfg, progress)
    pooled = pool_stage(cfg, progress)
    if pooled:
        extra["pool"] = {"seeds": specs.pool_seeds(cfg), "checkpoints": [str(p) for p in pooled]}
    out = eval_dir(cfg, ckpt)
    return evaluate(cfg, ckpt, out, extra, progress), out / RESULT
