"""Two sets of evaluations on the same trials -> a paired comparison, cell by cell.

An ablation here is "the candidate against the recipe on the same layouts": with the same eval
seed both sides see the same block and sheet placements, so each trial is a pair. A paired count
(trials only one side won) separates the two far better than two independent intervals, which at
250 trials overlap for any difference under ~15 points. Reads result.json files only.

    python -m spanexp.analysis.compare BASE_DIR CANDIDATE_DIR [--by situation block_position] [--out FILE.md]
    python -m spanexp.analysis.compare results/table1 OTHER_RUN/table1 --per model   # two runs of a whole sweep
"""
from __future__ import annotations

import argparse
import itertools
import sys
from pathlib import Path
from typing import Optional, Sequence

import pandas as pd

from .. import io
from ..eval.metrics import mcnemar_exact
from .aggregate import PAPER_SITUATIONS, find_results, trials_frame

PAIR = ("task", "situation", "block_position", "place_position", "trial_seed")  # what makes two trials the same
GROUPS = ("situation", "block_position", "place_position", "taught", "place_taught", "task")
PER = ("model", "alpha", "seed")  # --per: pair only trials that also share these (two runs of one sweep, model by model)


class CompareError(ValueError):
    """The two sides cannot be paired; the message says why and what to pass instead."""


def load_side(root: str | Path, name: str, per: Sequence[str] = ()) -> pd.DataFrame:
    """The trials under `root`, one per layout (and per `per` value: model, alpha, training seed)."""
    _check_per(per)
    results, bad = find_results([root])
    for path, why in bad:
        print(f"[compare] skipped {path}: {why}", file=sys.stderr)
    if not results:
        raise CompareError(f"{name} {root}: no result.json under it. Pass the folder an evaluation or a sweep "
                           f"wrote (e.g. runs/eval or multirun/<sweep>)")
    df = trials_frame(results)
    for col in ("place_position", *PER):  # "-" for none, so that --per can pair and group on them
        df[col] = df[col].astype(object).where(df[col].notna(), "-")
    if df.trial_seed.isna().any():
        raise CompareError(f"{name} {root}: {int(df.trial_seed.isna().sum())} trials record no layout seed, so they "
                           f"cannot be paired; evaluate the checkpoint again with spanexp-eval")
    dup = df.duplicated([*PAIR, *per], keep=False)
    if dup.any():
        first = df[dup].iloc[0]
        rest = [c for c in PER if c not in per]
        fits = [[*per, *more] for n in range(1, len(rest) + 1) for more in itertools.combinations(rest, n)
                if not df.duplicated([*PAIR, *per, *more]).any()]  # the fewest --per columns that tell them apart
        hint = f", or pair within them with --per {' '.join(fits[0])}" if fits else ""
        raise CompareError(f"{name} {root}: {int(dup.sum())} trials share a layout with another trial (e.g. "
                           f"{first.situation}, block {first.block_position}, trial seed {first.trial_seed}), so "
                           f"they cannot be paired: pass one training seed's (one checkpoint's) results per side{hint}")
    return df


def _check_per(per: Sequence[str]) -> None:
    bad = [c for c in per if c not in PER]
    if bad:
        raise CompareError(f"--per {' '.join(bad)}: not a column to pair within; choose from {', '.join(PER)}")


def pair(base: pd.DataFrame, cand: pd.DataFrame, per: Sequence[str] = ()) -> tuple[pd.DataFrame, int, int]:
    """Inner join on the trial's layout (and `per`); also returns how many trials each side had unpaired."""
    _check_per(per)
    on = [*PAIR, *per]
    keep = [*on, "taught", "place_taught", "success"]
    m = base[keep].merge(cand[[*on, "success"]], on=on, suffixes=("_base", "_cand"))
    if m.empty:
        raise CompareError("no trial of the candidate has the layout of a trial of the base. Both sides must be "
                           "evaluated with the same eval.seed, positions and trials_per_position")
    return m, len(base) - len(m), len(cand) - len(m)


def _row(m: pd.DataFrame) -> dict:
    b = int((m.success_base & ~m.success_cand).sum())
    c = int((~m.success_base & m.success_cand).sum())
    n = len(m)
    base, cand = 100 * m.success_base.mean(), 100 * m.success_cand.mean()
    return {"n": n, "base_%": round(base, 1), "candidate_%": round(cand, 1), "diff": round(cand - base, 1),
            "only_base": b, "only_candidate": c, "p_mcnemar": mcnemar_exact(b, c)}


def compare(base: pd.DataFrame, cand: pd.DataFrame, by: Sequence[str] = ("situation",),
            per: Sequence[str] = ()) -> pd.DataFrame:
    """One row per group of `per` and `by` (situations in the paper's order) and a last row over all pairs."""
    return paired_table(pair(base, cand, per)[0], groups(by, per))


def groups(by: Sequence[str], per: Sequence[str]) -> list[str]:
    """The table's rows: one per `per` value first (each model of a sweep), then by `by`."""
    return [*per, *(g for g in by if g not in per)]


def paired_table(m: pd.DataFrame, by: Sequence[str] = ("situation",)) -> pd.DataFrame:
    """compare() on trials already paired by `pair`."""
    bad = [g for g in by if g not in GROUPS and g not in PER]
    if bad:
        raise CompareError(f"--by {' '.join(bad)}: not a column to group by; choose from {', '.join(GROUPS + PER)}")
    rows = []
    if by:
        order = {s: i for i, s in enumerate(PAPER_SITUATIONS)}
        groups = sorted(m.groupby(list(by)), key=lambda g: tuple((order.get(v, len(order)), str(v)) for v in g[0]))
        rows = [{**dict(zip(by, k)), **_row(sel)} for k, sel in groups]
    rows.append({**({g: "all" for g in by} if by else {"trials": "all"}), **_row(m)})
    return pd.DataFrame(rows)


def main(argv: Optional[list[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m spanexp.analysis.compare", description=__doc__.split("\n\n")[0])
    ap.add_argument("base", help="folder of the reference's result.json files (e.g. runs/eval of the recipe's net)")
    ap.add_argument("candidate", help="folder of the candidate's, evaluated on the same trials")
    ap.add_argument("--by", nargs="*", default=["situation"], help=f"group by these ({', '.join(GROUPS)}); none: one row")
    ap.add_argument("--per", nargs="*", default=[], help=f"pair only trials that also share these ({', '.join(PER)}) "
                    "and give a row per value: two runs of a whole sweep, e.g. --per model for Table I")
    ap.add_argument("--out", type=Path, help="also write the table here (Markdown)")
    a = ap.parse_args(argv)
    try:
        base, cand = load_side(a.base, "base", a.per), load_side(a.candidate, "candidate", a.per)
        paired, ub, uc = pair(base, cand, a.per)
        table = paired_table(paired, groups(a.by, a.per))
    except CompareError as err:
        print(f"[compare] {err}", file=sys.stderr)
        return 2
    text = table.to_markdown(index=False, floatfmt=[".2g" if c == "p_mcnemar" else ".1f" for c in table.columns])
    if ub or uc:
        text += f"\n\n{ub} base and {uc} candidate trials had no partner and are left out."
    print(text)
    if a.out:
        io.write_bytes(a.out, (text + "\n").encode())
    return 0


if __name__ == "__main__":
    sys.exit(main())
