"""Config (Hydra / OmegaConf) -> the plain, validated objects each layer takes.

One function per layer, so a value set on the command line reaches its code through one
object, and a bad value fails here, before any work, naming the field and what it accepts.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

import numpy as np
from omegaconf import DictConfig, OmegaConf

from ..data.collect import CollectSpec
from ..data.dataset import Dataset
from ..models import precision
from ..sim import layout
from ..sim.expert import ExpertConfig
from ..sim.perturbation import PerturbationConfig
from ..sim.situation import Situation, make_situation, parse_rgba
from ..sim.tasks import TaskSpec
from . import redraw


class ConfigError(ValueError):
    """A config value that cannot work; the message names the field, the value and the fix."""


def plain(cfg: Any) -> Any:
    """A resolved plain container (dicts/lists), e.g. for JSON or checkpoint hyperparameters."""
    if isinstance(cfg, DictConfig) or OmegaConf.is_config(cfg):
        return OmegaConf.to_container(cfg, resolve=True)
    return cfg


def redraw_settings(cfg: DictConfig) -> Optional[dict[str, Any]]:
    """`selection.redraw` as plain values, its objects filled in (redraw.objects): what the rule and the key read."""
    sel = cfg.get("selection")
    raw = plain(sel.get("redraw")) if sel is not None else None
    if not raw:
        return None
    chosen = raw.get("objects")
    if chosen is not None and not isinstance(chosen, (list, tuple)):
        raise ConfigError(f"selection.redraw.objects={chosen!r}: give a list of objects (e.g. [block, sheet]), [] for "
                          "off, or null for the task's attention_objects on a model with a point loss")
    point_loss = cfg.model.get("alpha") or 0.0  # a model without the field has no point loss
    return dict(raw, objects=redraw.objects(chosen, plain(cfg.task.get("attention_objects")), point_loss))


def task_spec(task: Mapping[str, Any]) -> TaskSpec:
    try:
        spec = TaskSpec(
            name=str(task["name"]),
            episode_steps=int(task["episode_steps"]),
            placement_noise=float(task["placement_noise"]),
            image_size=int(task["image_size"]),
        )
        positions(task.get("positions", layout.LABELS), "task.positions")
        positions(task.get("taught", layout.TAUGHT), "task.taught")
    except (ValueError, TypeError, KeyError) as err:
        raise ConfigError(str(err)) from None
    return spec


def situation(cfg: Mapping[str, Any]) -> Situation:
    try:
        return make_situation(plain(cfg))
    except (ValueError, TypeError) as err:
        raise ConfigError(str(err)) from None


def positions(values: Any, field: str) -> list[layout.Slot]:
    """Labels A..E or lateral offsets in metres; anything else fails naming `field`."""
    values = plain(values)
    if isinstance(values, (str, int, float)):
        values = [values]
    try:
        return layout.resolve_all(values)
    except ValueError as err:
        raise ConfigError(f"{field}: {err}") from None


def expert(cfg: Mapping[str, Any]) -> ExpertConfig:
    cfg = plain(cfg)
    try:
        ec = ExpertConfig(**cfg)
    except TypeError as err:
        raise ConfigError(f"expert: {err}; fields are {', '.join(ExpertConfig.__dataclass_fields__)}") from None
    if ec.close_steps < 1 or min(ec.timing_jitter, ec.offset_jitter, ec.height_jitter) < 0:
        raise ConfigError(f"expert: {ec} has a negative jitter or close_steps < 1")
    return ec


def selection_rollout(cfg: DictConfig) -> dict[str, Any]:
    """How the selection's rollouts drive the net: as evaluation does (conf/eval/default.yaml) when the
    config has an eval group, else its defaults; `spanexp-train` alone has none, or (with threads=one)
    one that holds only the thread count, and must key and select as `spanexp-run` does."""
    return {"input_mix": float(OmegaConf.select(cfg, "eval.input_mix", default=1.0)),
            "precision": eval_precision(cfg)}


def eval_precision(cfg: DictConfig, trained: Optional[Sequence[Optional[str]]] = None) -> str:
    """eval.precision with `auto` resolved for this CPU (bf16 where it has bfloat16 units, else fp32)
    and, given `trained` (the nets' trainer.precision), for the nets: fp32 if any was trained so."""
    try:
        return precision.eval_precision(OmegaConf.select(cfg, "eval.precision", default="auto"), trained=trained)
    except ValueError as err:
        raise ConfigError(str(err)) from None


def train_precision(cfg: DictConfig) -> str:
    """trainer.precision with `auto` resolved for this CPU (bf16-mixed where it has bfloat16 units, else 32-true)."""
    return precision.train_precision(cfg.trainer.precision)


def demo_situation_key(cfg: DictConfig) -> str:
    """Demos are recorded in `train_situation` when the config has one (train/eval/run: the
    model is evaluated in `situation` but trained on demos of the training situation), and in
    `situation` for spanexp-collect."""
    return "train_situation" if cfg.get("train_situation") is not None else "situation"


def collect_spec(cfg: DictConfig) -> CollectSpec:
    """The demos of `cfg.task` in the demo situation with `data_seed` (null: `seed`)."""
    spec = task_spec(cfg.task)
    demos = cfg.task.demos
    noise = demos.get("placement_noise")
    if noise is not None:  # the demos may scatter the block more than the evaluation does
        try:
            spec = task_spec({**plain(cfg.task), "placement_noise": noise})
        except ConfigError as err:
            raise ConfigError(str(err).replace("task.placement_noise", "task.demos.placement_noise")) from None
    blocks = [s.label for s in positions(demos.positions, "task.demos.positions")]
    places = [s.label for s in positions(demos.places, "task.demos.places")] if spec.with_sheet else []
    per = int(demos.per_position)
    if per < 1:
        raise ConfigError(f"task.demos.per_position={per}: record at least 1 demo per position")
    args = (spec, situation(cfg[demo_situation_key(cfg)]), tuple(blocks), tuple(places), per, data_seed(cfg),
            expert(cfg.expert), perturbation(demos.get("perturbation")), table_colours(demos.get("table_colours")),
            block_spread(demos.get("block_spread"), spec), sheet_spread(demos.get("sheet_spread"), spec))
    # null: off, 8 views, half block-coloured, like the block; random spread
    options = ("ghosts", "ghost_views", "ghost_block_share", "ghost_like_block", "block_spread_even")
    ghosts = {k: demos[k] for k in options if demos.get(k) is not None}
    try:  # CollectSpec checks the ghosts
        return CollectSpec(*args, **ghosts)
    except ValueError as err:
        raise ConfigError(str(err)) from None


def init_seed(cfg: DictConfig) -> Optional[int]:
    """The initial weights' own seed, or None (they come from `seed`'s draw)."""
    seed = cfg.get("init_seed")
    if seed is not None and (not isinstance(seed, int) or isinstance(seed, bool)):
        raise ConfigError(f"init_seed={seed!r} must be an integer, or null to draw the initial weights from seed")
    return seed


def integer(name: str, value: Any) -> int:
    """An integer option, or a ConfigError that names it (int('abc') alone names nothing)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigError(f"{name}={value!r} must be an integer")
    return value


def data_seed(cfg: DictConfig) -> int:
    """The demos' seed: `data_seed`, or `seed` when it is null, so that training seeds can be
    compared on one demo set (a training's own draws use `seed`)."""
    name, seed = ("data_seed", cfg.get("data_seed")) if cfg.get("data_seed") is not None else ("seed", cfg.seed)
    return integer(name, seed)


def block_spread(value: Any, demo_task: TaskSpec) -> float:
    """`task.demos.block_spread` (m, null / absent / 0 = off). Spread and the demos' placement noise
    together stay within half the A..E spacing, so every demo's block starts nearer its taught
    position than any other: the untaught positions stay untaught."""
    return spread(value, demo_task, "block_spread", "block would start")


def sheet_spread(value: Any, demo_task: TaskSpec) -> float:
    """`task.demos.sheet_spread` (pick_place): each demo's sheet moves along the line by its own
    draw, within the same room as the block's, so the untaught places stay untaught."""
    if value and not demo_task.with_sheet:
        raise ConfigError(f"task.demos.sheet_spread={value}: task {demo_task.name} has no sheet; it applies to pick_place")
    return spread(value, demo_task, "sheet_spread", "sheet would stand")


def spread(value: Any, demo_task: TaskSpec, name: str, what: str) -> float:
    """`task.demos.<name>` (m, null / absent / 0 = off), within half the A..E spacing with the demos'
    placement noise, so that no demo's `what` stands nearer an untaught position than its own."""
    if value is None:
        return 0.0
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"task.demos.{name}={value!r}: give a distance in metres, or null")
    room = layout.SPACING / 2 - demo_task.placement_noise
    if not 0.0 <= value <= room + 1e-12:
        raise ConfigError(f"task.demos.{name}={value} must lie in [0, {room:.3f}] m: with the demos' placement "
                          f"noise ({demo_task.placement_noise} m) it may reach at most half the {layout.SPACING} m spacing, "
                          f"or a demo's {what} nearer an untaught position than its own; lower task.demos.{name} "
                          f"(null turns it off)")
    return float(value)


def table_colours(value: Any) -> tuple[tuple[float, float, float, float], ...]:
    """`task.demos.table_colours`: null / absent / [] = every demo on the situation's table."""
    if value is None:
        return ()
    value = plain(value)
    if not isinstance(value, (list, tuple)):
        raise ConfigError(f"task.demos.table_colours={value!r}: give a list of [r, g, b, a] colours in 0..1, or null")
    try:
        return tuple(parse_rgba(c, f"task.demos.table_colours[{i}]") for i, c in enumerate(value))
    except ValueError as err:
        raise ConfigError(str(err)) from None


def perturbation(cfg: Optional[Mapping[str, Any]]) -> Optional[PerturbationConfig]:
    """`task.demos.perturbation`: null / absent / std 0 = clean demos."""
    if cfg is None:
        return None
    cfg = plain(cfg)
    if not isinstance(cfg, dict):
        raise ConfigError(f"task.demos.perturbation={cfg!r}: give a mapping with std (rad), tau (steps), calm_steps, grasp_offset (m, x y z), or null")
    try:
        pc = PerturbationConfig(**cfg)
    except TypeError as err:
        raise ConfigError(f"task.demos.perturbation: {err}; fields are "
                          f"{', '.join(PerturbationConfig.__dataclass_fields__)}") from None
    except ValueError as err:
        raise ConfigError(str(err)) from None
    return pc if pc.active else None


def validate_model(cfg: DictConfig) -> None:
    """Build the net once (cheap, no Lightning import) so a bad model value fails before demos are collected."""
    from ..data.augmentation import Augmentation
    from ..models.registry import check_model

    try:
        check_model(plain(cfg.model))
        if cfg.get("augmentation") is not None:
            Augmentation(**plain(cfg.augmentation))
    except (ValueError, TypeError) as err:
        raise ConfigError(str(err)) from None
    init_checkpoint(cfg)


def dataset_fits(cfg: DictConfig, dataset: Dataset) -> None:
    """The frames and joints of `dataset` must be the sizes the net is built for; a robot's own
    episodes (dataset_dir=...) otherwise fail deep in the first training step with a tensor error,
    and the selection's simulator rollouts at its first check, 20 epochs in."""
    net = cfg.model.net
    have = {"image_size": dataset.manifest.get("image_size"), "joint_dim": dataset.joint_dim}
    differ = [f"{name} {have[name]} in the dataset, {net.get(name)} in the model"
              for name in ("image_size", "joint_dim") if have[name] is not None and net.get(name) is not None
              and int(have[name]) != int(net.get(name))]
    if differ:
        fix = " ".join(f"task.{name}={have[name]}" for name in ("image_size", "joint_dim") if have[name] is not None)
        raise ConfigError(f"dataset {dataset.root} does not fit the model ({'; '.join(differ)}): for these episodes "
                          f"set {fix}, or use a dataset of task={cfg.task.name}")
    if dataset.imported and int((cfg.get("selection") or {}).get("every_n_epochs", 0) or 0) > 0:
        raise ConfigError(f"dataset {dataset.root} was imported ({dataset.manifest.get('source')}), not recorded in the "
                          "simulator, so the checkpoint selection's closed-loop rollouts in the simulator cannot judge "
                          "nets trained on it: add selection=off (model.ckpt is then the last epoch's weights)")


def init_checkpoint(cfg: DictConfig) -> Optional[dict[str, Any]]:
    """`init_ckpt`: a model.ckpt to start training from (fine-tuning on other demos), or None.
    Checked before any work: the file must be a spanexp checkpoint of the same net (name, sizes)
    and joints as `cfg.model`. Returns its path, sha256, net weights and joint bounds."""
    path = cfg.get("init_ckpt")
    if path is None:
        return None
    from .. import io
    from ..models.registry import load_trained

    path = Path(str(path)).expanduser()
    if not path.is_file():
        raise ConfigError(f"init_ckpt={path}: no such file; give a model.ckpt written by spanexp-train, or null")
    trained, meta = load_trained(str(path))
    want, have = plain(cfg.model), meta.get("model", {})
    wnet, hnet = want.get("net", {}), have.get("net", {})
    differ = [f"model.net.{k}: {hnet.get(k)!r} in the checkpoint, {wnet.get(k)!r} here"
              for k in sorted(set(wnet) | set(hnet)) if wnet.get(k) != hnet.get(k)]
    if have.get("name") != want.get("name"):
        differ.insert(0, f"model: {have.get('name')!r} in the checkpoint, {want.get('name')!r} here")
    if differ:
        raise ConfigError(f"init_ckpt={path} is another net ({'; '.join(differ)}): fine-tune with the model "
                          "it was trained as")
    return {"path": str(path.resolve()), "sha256": io.sha256_file(path),
            "net": trained.net.state_dict(), "bounds": trained.joint_bounds.numpy().astype(np.float64)}


def validate_trainer(cfg: DictConfig) -> None:
    """Lightning reads max_epochs=-1 as 'train forever' and 0 as 'train nothing'; neither is a
    training the cache could hold, so both fail here, before the demos are collected."""
    tc = cfg.trainer
    for name in ("max_epochs", "check_val_every_n_epoch", "log_every_n_steps"):
        value = tc.get(name)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ConfigError(f"trainer.{name}={value!r} must be an integer >= 1")
    keep = tc.get("keep_every_n_epochs", 0)
    if isinstance(keep, bool) or not isinstance(keep, int) or keep < 0:
        raise ConfigError(f"trainer.keep_every_n_epochs={keep!r} must be an integer >= 0 (0 = keep no epoch checkpoints)")
    if keep > tc.max_epochs:
        raise ConfigError(f"trainer.keep_every_n_epochs={keep} is more than trainer.max_epochs={tc.max_epochs}, so no "
                          f"epoch checkpoint would be kept: give at most {tc.max_epochs}")
    average = cfg.model.get("average_from_epoch") or 0
    if isinstance(average, int) and average > tc.max_epochs:
        raise ConfigError(f"model.average_from_epoch={average} is past trainer.max_epochs={tc.max_epochs}, so no "
                          f"epoch would be averaged: give at most {tc.max_epochs} (0 = off)")
    if not float(tc.get("gradient_clip_val") or 0.0) >= 0.0:
        raise ConfigError(f"trainer.gradient_clip_val={tc.gradient_clip_val!r} must be >= 0 (0 or null = no clipping)")


def validate_eval(cfg: DictConfig) -> None:
    ev = cfg.eval
    workers = ev.get("n_workers", 1)
    if str(workers) != "auto" and not (isinstance(workers, int) and not isinstance(workers, bool) and workers >= 1):
        raise ConfigError(f"eval.n_workers={workers!r}: use a positive integer or auto")
    mix = float(ev.input_mix)
    if not 0.0 <= mix <= 1.0:
        raise ConfigError(f"eval.input_mix={mix} must lie in [0, 1] (1 = feed back the measured joints only)")
    eval_precision(cfg)
    if str(cfg.policy) not in ("model", "expert", "hold"):
        raise ConfigError(f"policy={cfg.policy!r} is unknown: use model, expert or hold")
    pool_seeds(cfg)
    ensemble_reduce(cfg)


def ensemble_reduce(cfg: DictConfig) -> str:
    """eval.ensemble_reduce, checked: how a pool's joint targets are combined (mean when absent)."""
    from ..policy.ensemble import REDUCTIONS

    reduce = str(cfg.eval.get("ensemble_reduce", "mean"))
    if reduce not in REDUCTIONS:
        raise ConfigError(f"eval.ensemble_reduce={reduce}: use {' or '.join(REDUCTIONS)}")
    return reduce


def pool_seeds(cfg: DictConfig) -> list[int]:
    """eval.pool_seeds, checked: the other training seeds whose nets join this job's ([] = none)."""
    seeds = cfg.eval.get("pool_seeds") or []
    if isinstance(seeds, (str, int)) or not all(isinstance(s, int) and not isinstance(s, bool) for s in seeds):
        raise ConfigError(f"eval.pool_seeds={seeds!r}: give a list of training seeds, e.g. eval.pool_seeds=[1,2]")
    seeds = list(seeds)
    if not seeds:
        return seeds
    if str(cfg.policy) != "model":
        raise ConfigError(f"eval.pool_seeds pools trained nets, but policy={cfg.policy}: leave it empty")
    if cfg.get("ckpt_path"):
        raise ConfigError("eval.pool_seeds trains this config at more seeds, but ckpt_path names a checkpoint already: "
                          "give the other nets' files as eval.ensemble=[...] instead, or leave ckpt_path unset")
    if cfg.seed in seeds or len(set(seeds)) != len(seeds):
        raise ConfigError(f"eval.pool_seeds={seeds} with seed={cfg.seed}: give each other training seed once, "
                          "without the job's own")
    return seeds
