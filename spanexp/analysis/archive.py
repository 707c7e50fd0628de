"""Copy a sweep's outputs into `results/` so they can be committed and re-evaluated.

Sweep jobs keep their result.json under `multirun/<sweep>/<job>/`, their figures in the
evaluation cache and their checkpoint in the training cache; none of those belong in git.
This copies, per job: result.json (with an `archived` field naming the copies), the PNG
figures (videos with `--videos`), and each training's `model.ckpt` + `train.json` once.

    python -m spanexp.analysis.archive multirun results [--videos]
    python -m spanexp.analysis.archive multirun/table3 results --as history/table3_old   # a replaced run
    python -m spanexp.analysis.archive --move results/table1 results/history/table1_old   # a committed one
    python -m spanexp.analysis.archive <folder of spanexp-eval eval_dirs> results --as table3_grips   # one-off evaluations

Checkpoint links are relative to where each result.json lands, so archive a run straight to
its final place (`--as`), or move a committed one with `--move`, which re-points its links.
"""
from __future__ import annotations

import argparse
import os
import shutil
import sys
from pathlib import Path

from .. import io


def _copy(src: Path, dst: Path) -> None:
    dst.parent.mkdir(parents=True, exist_ok=True)
    tmp = dst.with_name(dst.name + ".tmp")
    shutil.copyfile(src, tmp)
    tmp.replace(dst)


def checkpoint_dir(ckpt: Path, checkpoints: Path) -> Path:
    """Where a training's checkpoint goes: its cache folder's name (plus `-epoch_NNN` for a kept
    checkpoint that an ensemble pooled), or, where that name already holds other weights (the
    same config trained again: another thread count, a resume), that name plus the new weights'
    hash, so that no committed result loses the checkpoint it names."""
    name = ckpt.parent.name if ckpt.name == "model.ckpt" else f"{_run_dir(ckpt).name}-{ckpt.stem}"
    target = checkpoints / name
    if (target / "model.ckpt").is_file():
        digest = io.sha256_file(ckpt)
        if io.sha256_file(target / "model.ckpt") != digest:
            target = checkpoints / f"{name}-{digest[:8]}"
            if not (target / "model.ckpt").is_file():
                print(f"[spanexp] {checkpoints / name} holds another training of the same config; "
                      f"this one goes to {target}", file=sys.stderr)
    return target


def archive_job(path: Path, result: dict, inputs: Path, out: Path, videos: bool = False,
                folder: str | None = None) -> Path:
    """One job's files -> out/<folder or sweep>/jobs/<job>/ (+ out/checkpoints/<training>/)."""
    job = path.parent.resolve().relative_to(inputs.resolve())
    # multirun/<sweep>/<job>/: the directory says which sweep the job belongs to (a cached
    # result may have been evaluated first for another sweep)
    if len(job.parts) > 1:
        sweep, job = job.parts[0], Path(*job.parts[1:])
    else:
        sweep = result.get("sweep") or (Path(folder).name if folder else "sweep")
    dest = out / (folder or sweep) / "jobs" / job
    archived: dict = {"figures": {}}
    if result.get("sweep") not in (None, sweep):  # None: a spanexp-eval run, its folder stands for the sweep
        archived["first_evaluated_for"] = result["sweep"]
    if result.get("sweep") != sweep:
        result = dict(result, sweep=sweep)
    eval_dir = Path(result.get("cached_result", path)).parent
    for name, rel in (result.get("figures") or {}).items():
        src = eval_dir / rel
        if src.is_file() and (videos or src.suffix == ".png"):
            _copy(src, dest / src.name)
            archived["figures"][name] = src.name
    ckpt = Path(result["checkpoint"]) if result.get("checkpoint") else None
    if ckpt is not None and ckpt.is_file():
        archived["checkpoint"] = _archive_checkpoint(ckpt, out / "checkpoints", dest)
    pooled = [Path(p) for p in result.get("ensemble") or []]
    if pooled and all(p.is_file() for p in pooled):  # the pool's other nets, so that it can be replayed too
        archived["ensemble"] = [_archive_checkpoint(p, out / "checkpoints", dest) for p in pooled]
    io.write_json(dest / "result.json", dict(result, archived=archived))
    return dest


def _run_dir(ckpt: Path) -> Path:
    """The training folder of `<run>/model.ckpt` or `<run>/checkpoints/epoch_NNN.ckpt`."""
    return ckpt.parent if ckpt.name == "model.ckpt" else ckpt.parent.parent


def _archive_checkpoint(ckpt: Path, checkpoints: Path, dest: Path) -> str:
    """Copy one checkpoint (and its training's train.json) once; its link relative to `dest`."""
    train_dir = checkpoint_dir(ckpt, checkpoints)
    if not (train_dir / "model.ckpt").is_file():
        _copy(ckpt, train_dir / "model.ckpt")
        if (_run_dir(ckpt) / "train.json").is_file():
            _copy(_run_dir(ckpt) / "train.json", train_dir / "train.json")
    return os.path.relpath(train_dir / "model.ckpt", dest)


def archive(inputs: Path, out: Path, videos: bool = False, folder: str | None = None) -> list[Path]:
    """Every job under `inputs` (a job shared by two sweeps is archived under both). With `folder`,
    also `spanexp-eval` results (no sweep; `inputs` then holds their eval_dirs), each job named
    after its eval_dir."""
    done = []
    for path in sorted(inputs.rglob("result.json")):
        try:
            result = io.read_json(path)
            if "trials" not in result:
                raise ValueError("not a spanexp result (no trials)")
            if result.get("sweep") is None and folder is None:
                raise ValueError("a spanexp-eval result, outside any sweep: pass --as FOLDER to archive it")
        except (ValueError, OSError) as err:
            print(f"[spanexp] skipped {path}: {err}", file=sys.stderr)
            continue
        done.append(archive_job(path, result, inputs, out, videos, folder))
    return done


def move(src: Path, dst: Path) -> list[Path]:
    """Move an archived sweep folder (e.g. results/table1 -> results/history/table1_old) and
    re-point each result's relative checkpoint link, which a plain `mv` would break. Every
    link is checked before anything moves, so a bad link leaves the folder where it was."""
    if not src.is_dir():
        raise FileNotFoundError(f"{src} is not a directory: pass an archived sweep folder such as results/table1")
    if dst.exists():
        raise FileExistsError(f"{dst} exists already: choose a new folder name, nothing was moved")
    linked = {}  # path under src -> (its result, the checkpoint it names, the pool's other nets)
    for path in sorted(src.rglob("result.json")):
        result = io.read_json(path)
        rel = result.get("archived", {}).get("checkpoint")
        if rel is None:
            continue
        targets = []
        for link in [rel, *result["archived"].get("ensemble", [])]:
            ckpt = (path.parent / link).resolve()
            if not ckpt.is_file():
                raise FileNotFoundError(f"{path} links to {link}, which does not exist; nothing was moved")
            targets.append(ckpt)
        linked[path.relative_to(src)] = (result, targets[0], targets[1:])
    dst.parent.mkdir(parents=True, exist_ok=True)
    shutil.move(str(src), str(dst))
    for rel_path, (result, ckpt, pooled) in linked.items():
        path = dst / rel_path
        result["archived"]["checkpoint"] = os.path.relpath(ckpt, path.parent.resolve())
        if pooled:
            result["archived"]["ensemble"] = [os.path.relpath(p, path.parent.resolve()) for p in pooled]
        io.write_json(path, result)
    return [dst / p for p in linked]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("inputs", type=Path, help="a multirun directory (e.g. multirun); with --move, "
                        "an archived sweep folder (e.g. results/table1)")
    parser.add_argument("out", type=Path, help="where to copy them (e.g. results); with --move, the folder's "
                        "new place (e.g. results/history/table1_old)")
    parser.add_argument("--videos", action="store_true", help="also copy the rollout MP4s")
    parser.add_argument("--as", dest="folder", help="folder under out instead of the sweep's name "
                        "(e.g. history/table3_old); checkpoints still go to out/checkpoints")
    parser.add_argument("--move", action="store_true", help="move a committed sweep folder, re-pointing its "
                        "checkpoint links")
    args = parser.parse_args(argv)
    if args.move:
        try:
            moved = move(args.inputs, args.out)
        except (FileNotFoundError, FileExistsError) as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
        print(f"moved {args.inputs} -> {args.out} ({len(moved)} checkpoint links re-pointed)")
        return 0
    if not args.inputs.is_dir():
        print(f"error: {args.inputs} is not a directory; pass the multirun directory of a sweep", file=sys.stderr)
        return 2
    done = archive(args.inputs, args.out, args.videos, args.folder)
    print(f"archived {len(done)} jobs into {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
