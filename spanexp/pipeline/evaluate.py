"""The evaluation stage: a policy x the simulator -> result.json (+ videos and figures)."""
from __future__ import annotations

import functools
import sys
import time
from pathlib import Path
from typing import Any, Optional

import numpy as np
from filelock import FileLock
from omegaconf import DictConfig
from tqdm import tqdm

from .. import io
from ..eval import outcome
from ..eval import protocol as proto
from ..eval.rollout import run_trial
from ..sim.env import make_env
from . import provenance, specs

RESULT = "result.json"
RESULT_FORMAT = "spanexp-result/1"


def eval_protocol(cfg: DictConfig) -> proto.Protocol:
    task = specs.task_spec(cfg.task)
    positions = specs.positions(cfg.eval.positions, "eval.positions")
    places = specs.positions(cfg.eval.places, "eval.places") if task.with_sheet else []
    taught = [s.label for s in specs.positions(cfg.task.taught, "task.taught")]
    try:
        return proto.Protocol(tuple(positions), tuple(places),
                              specs.integer("eval.trials_per_position", cfg.eval.trials_per_position),
                              specs.integer("eval.seed", cfg.eval.seed), tuple(taught))
    except ValueError as err:
        raise specs.ConfigError(str(err)) from None


def make_policy(cfg: DictConfig, env, ckpt: Optional[Path]):
    kind = str(cfg.policy)
    if kind == "expert":
        from ..eval.expert_policy import ExpertPolicy

        return ExpertPolicy(env.physics.model.ptr, env.spec.episode_steps)
    if kind == "hold":
        from ..policy.base import HoldStill

        return HoldStill()
    if kind != "model":
        raise specs.ConfigError(f"policy={kind!r} is unknown: use model, expert or hold")
    from ..models.registry import load_trained
    from ..policy.model_policy import ModelPolicy

    import torch

    torch.set_num_threads(int(cfg.eval.threads))
    policies = []
    precision = specs.eval_precision(cfg, trained_precisions(cfg, ckpt))
    for path in [ckpt, *ensemble_paths(cfg)]:
        trained, meta = load_trained(str(path))
        check_checkpoint(cfg, meta, path)
        policies.append(ModelPolicy(trained, input_mix=float(cfg.eval.input_mix), precision=precision))
    if len(policies) == 1:
        return policies[0]
    from ..policy.ensemble import EnsemblePolicy

    return EnsemblePolicy(policies, reduce=specs.ensemble_reduce(cfg))


def ensemble_paths(cfg: DictConfig) -> list[Path]:
    """eval.ensemble: more checkpoints whose joint targets are averaged with ckpt_path's (empty = one net)."""
    given = cfg.eval.get("ensemble") or []
    if isinstance(given, str) or not all(isinstance(p, str) for p in given):
        raise specs.ConfigError(f"eval.ensemble={given!r}: give a list of checkpoint files, "
                                "e.g. eval.ensemble=[run/checkpoints/epoch_140.ckpt,run/checkpoints/epoch_130.ckpt]")
    if given and str(cfg.policy) != "model":
        raise specs.ConfigError(f"eval.ensemble pools trained nets, but policy={cfg.policy}: leave it empty")
    folders = [p for p in given if Path(p).is_dir()]
    if folders:
        hints = [str(Path(p) / "model.ckpt") for p in folders if (Path(p) / "model.ckpt").is_file()]
        raise FileNotFoundError(f"eval.ensemble: {', '.join(folders)} is a folder, not a checkpoint file"
                                + (f": did you mean {', '.join(hints)}?" if hints else ""))
    missing = [p for p in given if not Path(p).is_file()]
    if missing:
        raise FileNotFoundError(f"eval.ensemble: {', '.join(missing)} not found: give checkpoint files written by "
                                "spanexp-train (model.ckpt or checkpoints/epoch_NNN.ckpt)")
    return [Path(p) for p in given]


def trained_precisions(cfg: DictConfig, ckpt: Optional[Path]) -> list[Optional[str]]:
    """The trainer.precision of ckpt_path's net and eval.ensemble's (None where unknown), for
    eval.precision=auto: a float32 net is evaluated in float32 on any CPU."""
    return [checkpoint_precision(p) for p in [ckpt, *ensemble_paths(cfg)]] if ckpt else []


@functools.lru_cache(maxsize=64)
def _meta_of(path: str, mtime_ns: int, size: int) -> Optional[dict]:
    import torch

    try:
        return torch.load(path, map_location="cpu", weights_only=True).get("spanexp", {})
    except Exception:  # a damaged file: load_trained says so, naming it and the fix
        return None


def checkpoint_meta(path: Path) -> Optional[dict]:
    """A checkpoint's spanexp metadata, read once per file version (None if unreadable)."""
    stat = Path(path).stat()
    return _meta_of(str(path), stat.st_mtime_ns, stat.st_size)


def checkpoint_precision(path: Path) -> Optional[str]:
    """The trainer.precision a checkpoint was trained in: from its own metadata, else from the
    train.json of the training that wrote it (checkpoints made before session 50); None if neither says."""
    meta = checkpoint_meta(path)
    if meta is None:
        return None
    if meta.get("precision"):  # written into every checkpoint since session 50
        return str(meta["precision"])
    here = Path(path).parent  # <run>/model.ckpt or <run>/checkpoints/epoch_NNN.ckpt
    for run in [here, *([here.parent] if here.name == "checkpoints" else [])]:
        info = run / "train.json"
        if info.is_file():
            key = io.read_json(info).get("key", {})
            if meta.get("train_key") in (None, io.config_hash(key)):  # that training's own record
                return key.get("trainer", {}).get("precision")
    return None


def check_checkpoint(cfg: DictConfig, meta: dict, ckpt: Path) -> None:
    trained_dim = int(meta["model"]["net"]["joint_dim"])
    if trained_dim != int(cfg.task.joint_dim):
        raise specs.ConfigError(f"checkpoint {ckpt} takes {trained_dim} joint values, but task={cfg.task.name} has "
                                f"{cfg.task.joint_dim}: evaluate it on the task it was trained for "
                                f"({meta.get('task', {}).get('name')})")
    if meta["model"]["name"] != cfg.model.name:
        raise specs.ConfigError(f"checkpoint {ckpt} holds a {meta['model']['name']} model, but model={cfg.model.name}: "
                                f"pass model={meta['model']['name']}")
    trained_size = int(meta["model"]["net"].get("image_size", 64))
    if trained_size != int(cfg.task.image_size):
        raise specs.ConfigError(f"checkpoint {ckpt} takes {trained_size}px images, task.image_size={cfg.task.image_size}")
    trained = meta.get("task") or {}
    if "places" in trained and bool(trained["places"]) != bool(cfg.task.get("places")):
        # same joints and frames, so nothing above tells them apart; every trial would just fail
        kind = {True: "pick-and-place (a block set down on a sheet)", False: "picking (no sheet)"}
        raise specs.ConfigError(f"checkpoint {ckpt} was trained for {kind[bool(trained['places'])]}, task="
                                f"{cfg.task.name} is {kind[bool(cfg.task.get('places'))]}: pass "
                                f"task={trained.get('name')}")


def eval_key(cfg: DictConfig, ckpt: Optional[Path]) -> dict:
    # same trials at any worker count; pool_seeds' nets are in `ensemble` by then, by their hashes
    ev = {k: v for k, v in specs.plain(cfg.eval).items() if k not in ("n_workers", "pool_seeds")}
    ev["precision"] = specs.eval_precision(cfg, trained_precisions(cfg, ckpt))  # auto: what this CPU runs these nets in
    if ev.get("ensemble"):  # by content, as ckpt; absent when empty, so one net's key is what it was
        ev["ensemble"] = [io.sha256_file(p) for p in ensemble_paths(cfg)]
    else:
        ev.pop("ensemble", None)
    if not ev.get("ensemble") or ev.get("ensemble_reduce") == "mean":  # the keys of pools made before the option
        ev.pop("ensemble_reduce", None)
    return {"format": RESULT_FORMAT, "policy": str(cfg.policy), "ckpt": io.sha256_file(ckpt) if ckpt else None,
            "task": specs.plain(cfg.task), "situation": specs.plain(cfg.situation), "eval": ev}


def evaluate(cfg: DictConfig, ckpt: Optional[Path], out_dir: Path, extra: Optional[dict] = None,
             progress: bool = True) -> dict:
    """Run the protocol (or return the finished result) and write out_dir/result.json."""
    key = io.config_hash(eval_key(cfg, ckpt))
    if str(cfg.policy) == "model":  # a net of another model or task fails here, not after the workers start
        for path in [ckpt, *ensemble_paths(cfg)]:
            meta = checkpoint_meta(path)
            if meta and "model" in meta:
                check_checkpoint(cfg, meta, Path(path))
    out_dir.mkdir(parents=True, exist_ok=True)
    result_path = out_dir / RESULT
    with FileLock(str(out_dir) + ".lock"):
        if result_path.is_file():
            try:
                cached = io.read_json(result_path)
            except ValueError:
                print(f"[spanexp] {result_path} is unreadable; evaluating again", file=sys.stderr)
            else:
                _check_same_evaluation(cfg, ckpt, key, cached, result_path)
                return cached
        return _evaluate(cfg, ckpt, out_dir, {**(extra or {}), "eval_key": key}, progress)


def _check_same_evaluation(cfg: DictConfig, ckpt: Optional[Path], key: str, cached: dict, path: Path) -> None:
    """A finished result is returned only for the evaluation it is of. The cache's own folders are
    named by the key, but an `eval_dir` given by hand may hold another checkpoint's or scene's
    result, which used to come back as this one's."""
    if "eval_key" in cached:
        same = cached["eval_key"] == key
    elif cfg.get("eval_dir"):  # written before results kept their key: what it names
        same = (cached.get("task"), cached.get("situation"), cached.get("checkpoint")) == (
            cfg.task.name, cfg.situation.name, str(ckpt) if ckpt else None)
    else:
        return
    if not same:
        raise specs.ConfigError(
            f"{path} holds another evaluation (checkpoint {cached.get('checkpoint')}, "
            f"{cached.get('task')}/{cached.get('situation')}; here {ckpt}, {cfg.task.name}/{cfg.situation.name}, "
            f"or other eval settings): give another eval_dir, or remove {path.parent} to evaluate there again")


def _evaluate(cfg: DictConfig, ckpt: Optional[Path], out_dir: Path, extra: dict, progress: bool) -> dict:
    protocol = eval_protocol(cfg)
    task = specs.task_spec(cfg.task)
    trials = protocol.trials()
    first = {}  # the first trial of each block position is recorded for the videos
    for i, (trial, _) in enumerate(trials):
        first.setdefault(trial.block.label, i)
    todo = [(i, trial, seed, bool(cfg.eval.videos) and first[trial.block.label] == i)
            for i, (trial, seed) in enumerate(trials)]
    n_workers = max(1, min(rollout_workers(cfg), len(todo)))
    name = cfg.model.name if cfg.policy == "model" else cfg.policy
    bar = tqdm(total=len(todo), desc=f"eval {name} {task.name}/{cfg.situation.name}", unit="trial",
               disable=not progress)
    to_px = _points_to_px(cfg, ckpt)  # loads and checks the checkpoint here, before any worker starts
    start = time.perf_counter()
    outcomes: dict[int, Any] = {}
    ok = 0
    for i, res in _rollouts(specs.plain(cfg), ckpt, todo, n_workers):
        outcomes[i] = res
        ok += res.success
        bar.update(1)
        bar.set_postfix(success=f"{ok}/{len(outcomes)}")
    bar.close()
    seconds = time.perf_counter() - start
    records: list[dict] = []
    videos: dict[str, Any] = {}
    states: list[tuple[str, np.ndarray]] = []  # LSTM states of every trial, for the PCA
    for i, trial, seed, record in todo:
        res = outcomes[i]
        rec = {"index": i, "seed": seed, "block_position": trial.block.label, "block_offset": trial.block.offset,
               "taught": protocol.is_taught(trial.block), "success": bool(res.success)}
        if trial.place is not None:
            rec.update(place_position=trial.place.label, place_taught=protocol.is_taught(trial.place))
        rec.update(outcome.classify(res.block_pos, res.success, res.sheet_xy, res.hand_pos))
        if res.attention is not None:
            rec["attention"] = res.attention
        records.append(rec)
        if record:
            videos[trial.block.label] = res
        if "hidden" in res.info:
            states.append((trial.block.label, res.info["hidden"]))
    rates, intervals = proto.summarize(records, task.with_sheet)
    figures = _figures(cfg, out_dir, videos, states, to_px) if cfg.eval.videos else {}
    result = _result(cfg, ckpt, records, rates, intervals, seconds, figures, extra)
    io.write_json(out_dir / RESULT, result)
    return result


# --- the rollouts, in this process or in spawned workers --------------------------------------
_WORKER: dict[str, Any] = {}


def rollout_workers(cfg: DictConfig) -> int:
    """eval.n_workers (validated by specs.validate_eval), where `auto` = the usable cores /
    eval.threads, or 1 when the job shares the machine (trainer.threads == 1, as `threads=one`
    sets) or runs inside a launcher's pool worker (joblib/loky workers cannot spawn)."""
    import multiprocessing as mp
    import os

    want = cfg.eval.get("n_workers", 1)
    in_pool = mp.current_process().name != "MainProcess"
    if str(want) == "auto":
        if in_pool or int(cfg.get("trainer", {}).get("threads", 2) or 2) == 1:
            return 1
        return max(1, len(os.sched_getaffinity(0)) // max(1, int(cfg.eval.threads)))
    n = int(want)  # checked by specs.validate_eval
    if n > 1 and in_pool:
        print(f"[spanexp] eval.n_workers={n} inside a launcher worker process: rolling out in this process",
              file=sys.stderr)
        return 1
    return n


def _worker_setup(cfg_plain: dict, ckpt: Optional[str]) -> None:
    from omegaconf import OmegaConf

    cfg = OmegaConf.create(cfg_plain)
    env = make_env(specs.task_spec(cfg.task), specs.situation(cfg.situation))
    policy = make_policy(cfg, env, Path(ckpt) if ckpt else None)
    to_px = getattr(getattr(policy, "net", None), "points_to_pixels", None)
    _WORKER.update(env=env, policy=policy, to_px=to_px)


def _worker_run(item: tuple) -> tuple[int, Any]:
    i, trial, seed, record = item
    res = run_trial(_WORKER["env"], _WORKER["policy"], trial, seed, record=record, points_to_px=_WORKER["to_px"])
    res.joints = None  # not needed here; keeps what crosses the process boundary small
    return i, res


def _rollouts(cfg_plain: dict, ckpt: Optional[Path], todo: list, n_workers: int):
    """Yield (index, TrialResult) for every trial. Every trial is reset from its own seed, so
    the outcome does not depend on which worker runs it or in which order."""
    ckpt_s = str(ckpt) if ckpt else None
    if n_workers <= 1:
        _worker_setup(cfg_plain, ckpt_s)
        try:
            yield from map(_worker_run, todo)
        finally:
            _WORKER.pop("env").close()
        return
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    # spawn: fresh processes, no inherited GL contexts or torch threads; a worker that dies
    # raises BrokenProcessPool here instead of hanging the job.
    with ProcessPoolExecutor(n_workers, mp_context=mp.get_context("spawn"), initializer=_worker_setup,
                             initargs=(cfg_plain, ckpt_s)) as pool:
        for future in as_completed([pool.submit(_worker_run, item) for item in todo]):
            yield future.result()


def _points_to_px(cfg: DictConfig, ckpt: Optional[Path]):
    """The net's point -> pixel map, for drawing (rebuilt here: the nets may live in workers)."""
    if str(cfg.policy) != "model" or ckpt is None:
        return None
    from ..models.registry import load_trained

    trained, meta = load_trained(str(ckpt))
    check_checkpoint(cfg, meta, ckpt)
    return trained.net.points_to_pixels


def _result(cfg, ckpt, records, rates, intervals, seconds, figures, extra) -> dict:
    att = [r["attention"] for r in records if "attention" in r]
    attention = None
    if att:
        attention = {"mean_object_distance_px": float(np.mean([a["mean_object_distance_px"] for a in att])),
                     "mean_jitter_px": float(np.mean([a["mean_jitter_px"] for a in att]))}
        starts = [a["start_nearest_point_px"] for a in att if "start_nearest_point_px" in a]
        if starts:
            attention["start_nearest_point_px"] = {n: float(np.mean([x[n] for x in starts])) for n in starts[0]}
    return {
        "format": RESULT_FORMAT,
        "task": cfg.task.name, "model": cfg.model.name if cfg.policy == "model" else str(cfg.policy),
        "policy": str(cfg.policy), "situation": cfg.situation.name,
        "alpha": float(cfg.model.get("alpha", 0.0)) if cfg.policy == "model" else None,
        "seed": int(cfg.seed), "sweep": cfg.get("sweep_name"),
        "checkpoint": str(ckpt) if ckpt else None,
        **({"ensemble": [str(p) for p in ensemble_paths(cfg)], "ensemble_reduce": specs.ensemble_reduce(cfg)}
           if cfg.eval.get("ensemble") else {}),
        "config": specs.plain(cfg),
        "trials": records,
        "success_rate": rates, "interval_99": intervals,
        "interval_method": "Wilson score interval (99%); normal_halfwidth = the paper's normal approximation "
                           "z*sqrt(p(1-p)/n), z = 2.576",
        "per_position": proto.per_position(records),
        "outcomes": outcome.counts(records),
        "attention": attention,
        "timings": {"eval_seconds": round(seconds, 2), **extra.get("timings", {})},
        "figures": figures,
        "provenance": {"command": provenance.command(), "overrides": provenance.overrides(),
                       "git": provenance.git_commit(), "versions": provenance.versions(),
                       "machine": {**provenance.machine(),
                                   "eval_precision": specs.eval_precision(cfg, trained_precisions(cfg, ckpt))}},
        **{k: v for k, v in extra.items() if k != "timings"},
    }


def _figures(cfg, out_dir: Path, videos: dict[str, Any], states: list, to_px) -> dict:
    from ..analysis import draw

    figs: dict[str, str] = {}
    strip_rows = []
    for label, res in sorted(videos.items()):
        enc = to_px(res.info["enc_points"]) if to_px and "enc_points" in res.info else None
        pred = to_px(res.info["points"]) if to_px and "points" in res.info else None
        figs[f"video_{label}"] = draw.write_attention_video(out_dir / f"rollout_{label}.mp4", res.frames, enc, pred).name
        strip_rows.append((f"{label} {'ok' if res.success else 'fail'}", draw.attention_frames(res.frames, enc, pred, 160)))
    if strip_rows:
        figs["strip"] = draw.write_strip(out_dir / "attention_strip.png", strip_rows).name
    if len(states) >= 2:
        title = f"{cfg.model.name} LSTM state, {cfg.task.name}/{cfg.situation.name}"
        figs["pca"] = draw.write_pca(out_dir / "lstm_pca.png", [s for _, s in states], [l for l, _ in states], title).name
    return figs
