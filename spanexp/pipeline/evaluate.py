"""The evaluation stage: a policy x the simulator -> result.json (+ videos and figures)."""
from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any, Optional

import numpy as np
from filelock import FileLock
from omegaconf import DictConfig
from tqdm import tqdm

from .. import io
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
        return proto.Protocol(tuple(positions), tuple(places), int(cfg.eval.trials_per_position),
                              int(cfg.eval.seed), tuple(taught))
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
    from ..models.registry import load_checkpoint
    from ..policy.model_policy import ModelPolicy

    module, meta = load_checkpoint(str(ckpt))
    check_checkpoint(cfg, meta, ckpt)
    import torch

    torch.set_num_threads(int(cfg.eval.threads))
    return ModelPolicy(module, input_mix=float(cfg.eval.input_mix), precision=str(cfg.eval.precision))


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


def eval_key(cfg: DictConfig, ckpt: Optional[Path]) -> dict:
    return {"format": RESULT_FORMAT, "policy": str(cfg.policy), "ckpt": io.sha256_file(ckpt) if ckpt else None,
            "task": specs.plain(cfg.task), "situation": specs.plain(cfg.situation), "eval": specs.plain(cfg.eval)}


def evaluate(cfg: DictConfig, ckpt: Optional[Path], out_dir: Path, extra: Optional[dict] = None,
             progress: bool = True) -> dict:
    """Run the protocol (or return the finished result) and write out_dir/result.json."""
    out_dir.mkdir(parents=True, exist_ok=True)
    result_path = out_dir / RESULT
    with FileLock(str(out_dir) + ".lock"):
        if result_path.is_file():
            try:
                return io.read_json(result_path)
            except ValueError:
                print(f"[spanexp] {result_path} is unreadable; evaluating again", file=sys.stderr)
        return _evaluate(cfg, ckpt, out_dir, extra or {}, progress)


def _evaluate(cfg: DictConfig, ckpt: Optional[Path], out_dir: Path, extra: dict, progress: bool) -> dict:
    protocol = eval_protocol(cfg)
    task = specs.task_spec(cfg.task)
    env = make_env(task, specs.situation(cfg.situation))
    policy = make_policy(cfg, env, ckpt)
    to_px = getattr(getattr(policy, "net", None), "points_to_pixels", None)
    records: list[dict] = []
    videos: dict[str, Any] = {}  # first trial of each block position, with frames
    states: list[tuple[str, np.ndarray]] = []  # LSTM states of every trial, for the PCA
    start = time.perf_counter()
    trials = protocol.trials()
    name = cfg.model.name if cfg.policy == "model" else cfg.policy
    bar = tqdm(trials, desc=f"eval {name} {task.name}/{cfg.situation.name}", unit="trial", disable=not progress)
    ok = 0
    for i, (trial, seed) in enumerate(bar):
        record = bool(cfg.eval.videos) and trial.block.label not in videos
        res = run_trial(env, policy, trial, seed, record=record, points_to_px=to_px)
        ok += res.success
        bar.set_postfix(success=f"{ok}/{i + 1}")
        rec = {"index": i, "seed": seed, "block_position": trial.block.label, "block_offset": trial.block.offset,
               "taught": protocol.is_taught(trial.block), "success": bool(res.success)}
        if trial.place is not None:
            rec.update(place_position=trial.place.label, place_taught=protocol.is_taught(trial.place))
        if res.attention is not None:
            rec["attention"] = res.attention
        records.append(rec)
        if record:
            videos[trial.block.label] = res
        if "hidden" in res.info:
            states.append((trial.block.label, res.info["hidden"]))
    env.close()
    seconds = time.perf_counter() - start
    rates, intervals = proto.summarize(records, task.with_sheet)
    figures = _figures(cfg, out_dir, videos, states, to_px) if cfg.eval.videos else {}
    result = _result(cfg, ckpt, records, rates, intervals, seconds, figures, extra)
    io.write_json(out_dir / RESULT, result)
    return result


def _result(cfg, ckpt, records, rates, intervals, seconds, figures, extra) -> dict:
    att = [r["attention"] for r in records if "attention" in r]
    attention = None
    if att:
        attention = {"mean_object_distance_px": float(np.mean([a["mean_object_distance_px"] for a in att])),
                     "mean_jitter_px": float(np.mean([a["mean_jitter_px"] for a in att]))}
    return {
        "format": RESULT_FORMAT,
        "task": cfg.task.name, "model": cfg.model.name if cfg.policy == "model" else str(cfg.policy),
        "policy": str(cfg.policy), "situation": cfg.situation.name,
        "alpha": float(cfg.model.get("alpha", 0.0)) if cfg.policy == "model" else None,
        "seed": int(cfg.seed), "sweep": cfg.get("sweep_name"),
        "checkpoint": str(ckpt) if ckpt else None,
        "config": specs.plain(cfg),
        "trials": records,
        "success_rate": rates, "interval_99": intervals,
        "interval_method": "Wilson score interval (99%); normal_halfwidth = the paper's normal approximation "
                           "z*sqrt(p(1-p)/n), z = 2.576",
        "per_position": proto.per_position(records),
        "attention": attention,
        "timings": {"eval_seconds": round(seconds, 2), **extra.get("timings", {})},
        "figures": figures,
        "provenance": {"command": provenance.command(), "overrides": provenance.overrides(),
                       "git": provenance.git_commit(), "versions": provenance.versions()},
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
