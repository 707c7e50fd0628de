"""Success per position at the checkpoints kept along one training (`trainer.keep_every_n_epochs`).

    python -m spanexp.eval.along <run_dir> [--from 200] [--to 250] [--seed 777] [--situation default] [overrides]

A selected `model.ckpt` is one draw from a path along which the untaught positions are often won and
lost from one kept checkpoint to the next (results/README.md, sessions 44-47), so a recipe change is
read along that path, not at the one checkpoint the selection landed on. Each checkpoint is
evaluated as `spanexp-eval ckpt_path=<it>` would, cached the same way (a second run only prints).
The default seed, 777, is a development seed: the tables' own evaluation seed (`eval.seed` in
conf/eval/default.yaml) must not be used to choose a recipe, so it is refused here."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from omegaconf import OmegaConf

from ..cli.common import CONFIG_PATH, USER_ERRORS
from ..pipeline.resume import kept_name

DEV_SEED = 777


def kept_checkpoints(run_dir: Path, first: int = 0, last: int | None = None) -> list[tuple[int, Path]]:
    """(epoch, path) of the kept checkpoints of `run_dir` with first <= epoch <= last, in epoch order."""
    folder = Path(run_dir) / "checkpoints"
    if not folder.is_dir():
        raise FileNotFoundError(f"{run_dir} has no checkpoints/ folder: give the run directory of a spanexp-train run "
                                "(the folder that holds train.json)")
    found = sorted((e, p) for p in folder.glob("epoch_*.ckpt") if (e := _epoch(p.name)) is not None)
    chosen = [(e, p) for e, p in found if e >= first and (last is None or e <= last)]
    if not chosen:
        span = f"{found[0][0]}-{found[-1][0]}" if found else "none"
        raise FileNotFoundError(f"{folder} has no kept checkpoint epoch_NNN.ckpt in epochs {first}-{last or 'end'} "
                                f"(kept: {span}); train with trainer.keep_every_n_epochs=<n> to keep them")
    return chosen



def _epoch(name: str) -> int | None:
    """The epochs done of a file `trainer.keep_every_n_epochs` kept (named by `kept_name`), else None."""
    digits = name[len("epoch_"):-len(".ckpt")]
    return int(digits) if digits.isdigit() and kept_name(int(digits)) == name else None


def eval_config(ckpt: Path, situation: str, seed: int, extra: list[str]):
    """The `spanexp-eval` config for one checkpoint: its own task and model, development trials, no videos."""
    from hydra import compose, initialize_config_dir

    from ..models.registry import load_trained

    meta = load_trained(str(ckpt))[1]
    own = {"task": meta.get("task", {}).get("name", "picking"), "model": meta["model"].get("name", "span")}
    given = {o.split("=", 1)[0] for o in extra}
    # `task=<file>` or `model=<file>` among the overrides wins: a training on one's own episodes may carry a task
    # name that no conf/task file has
    overrides = [f"{k}={v}" for k, v in own.items() if k not in given]
    overrides += [f"situation={situation}", f"ckpt_path={ckpt}", f"eval.seed={seed}", "eval.videos=false", *extra]
    with initialize_config_dir(config_dir=CONFIG_PATH, version_base="1.3"):
        return compose(config_name="eval", overrides=overrides)


def along(run_dir: Path, first: int = 0, last: int | None = None, situation: str = "default",
          seed: int = DEV_SEED, extra: list[str] = ()) -> list[dict]:
    """One row per kept checkpoint (and `model.ckpt`): its epoch and the wins and trials per position."""
    from ..pipeline import stages

    rows = []
    picks = kept_checkpoints(run_dir, first, last)
    model = Path(run_dir) / "model.ckpt"
    for epoch, ckpt in picks + ([("model", model)] if model.is_file() else []):
        result, _ = stages.eval_stage(eval_config(ckpt, situation, seed, list(extra)), progress=False)
        per = result["per_position"]
        rows.append({"epoch": epoch, **{p: (v["k"], v["n"]) for p, v in per.items()},
                     "taught": result["success_rate"].get("taught"), "untaught": result["success_rate"].get("untaught")})
        print(format_row(rows[-1]), flush=True)
    return rows


def format_row(row: dict) -> str:
    cells = " ".join(f"{p} {k}/{n}" for p, (k, n) in ((p, row[p]) for p in row if isinstance(row[p], tuple)))
    pct = lambda v: "-" if v is None else f"{100 * v:.0f}%"  # noqa: E731
    return f"{str(row['epoch']):>6}  {cells}  taught {pct(row['taught'])}  untaught {pct(row['untaught'])}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m spanexp.eval.along", description=__doc__.split("\n\n")[0])
    parser.add_argument("run_dir", type=Path, help="a spanexp-train run directory (holds train.json, checkpoints/)")
    parser.add_argument("--from", dest="first", type=int, default=0, help="first epoch to evaluate (default: all)")
    parser.add_argument("--to", dest="last", type=int, help="last epoch to evaluate (default: the last kept)")
    parser.add_argument("--seed", type=int, default=DEV_SEED, help=f"evaluation seed (default {DEV_SEED}, development)")
    parser.add_argument("--situation", default="default", help="a conf/situation name (default: default)")
    parser.add_argument("overrides", nargs="*", help="further spanexp-eval overrides, e.g. eval.trials_per_position=5")
    args = parser.parse_args(argv)
    table_seed = OmegaConf.load(Path(CONFIG_PATH) / "eval" / "default.yaml").seed
    if args.seed == table_seed:
        print(f"along: error: --seed {table_seed} is the tables' evaluation seed; read a training along its path on "
              f"development trials (e.g. the default {DEV_SEED})", file=sys.stderr)
        return 2
    try:
        along(args.run_dir, args.first, args.last, args.situation, args.seed, args.overrides)
    except USER_ERRORS as err:
        print(f"along: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
