"""Many result.json files -> the paper's tables (CSV + Markdown) and figures.

Reads result files only. A malformed file is reported by path and skipped. Trials of the same
cell (e.g. several seeds) are pooled: rates are k/n over all their trials.
"""
from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Iterable, Optional

import numpy as np
import pandas as pd

from .. import io
from ..eval import outcome
from ..eval.metrics import normal_halfwidth, wilson
from . import paper

REQUIRED = ("task", "model", "situation", "trials", "success_rate", "config")
PAPER_SITUATIONS = ("default", "dark", "background", "obstacles")  # Tables II and III, in the paper's order


def find_results(roots: Iterable[str | os.PathLike]) -> tuple[list[dict], list[tuple[str, str]]]:
    """Load every result.json under the roots; returns (results, [(path, why skipped)])."""
    results, bad, seen = [], [], set()
    for root in roots:
        for path in sorted(Path(root).rglob("result.json")):
            try:
                r = io.read_json(path)
                missing = [k for k in REQUIRED if k not in r]
                if missing:
                    raise ValueError(f"missing keys {missing}")
                if not isinstance(r["trials"], list) or not all("success" in t for t in r["trials"]):
                    raise ValueError("trials is not a list of outcomes")
            except (ValueError, OSError, TypeError) as err:
                bad.append((str(path), str(err)))
                continue
            key = identity(r)
            if key in seen:  # the job-dir copy and the cached original are one result
                continue
            seen.add(key)
            r["_path"] = str(path)
            results.append(r)
    return results, bad


def identity(r: dict) -> str:
    ev = r["config"].get("eval", {})
    return json.dumps([r["task"], r["model"], r["situation"], r.get("alpha"), r.get("seed"), r.get("checkpoint"),
                       ev.get("positions"), ev.get("trials_per_position"), ev.get("seed"), ev.get("input_mix"),
                       r.get("ensemble")],  # a pool led by a net is not that net
                      sort_keys=True, default=str)


def _named(label: str) -> bool:
    return label in "ABCDE" and len(label) == 1


def trials_frame(results: list[dict]) -> pd.DataFrame:
    """One row per trial. `labelled`: at a named position A..E of an evaluation of named positions
    only, the paper's protocol; a map over block offsets (the genmap) also passes A..E, with its own
    trials, and would otherwise add them to Tables I-III when a whole run is aggregated."""
    rows = []
    for r in results:
        protocol = all(_named(t["block_position"]) for t in r["trials"])
        for t in r["trials"]:
            dx, dy = t.get("sheet_dxy_m") or (None, None)
            gx, gy = t.get("grip_dxy_m") or (None, None)
            rows.append({"task": r["task"], "model": r["model"], "situation": r["situation"],
                         "alpha": r.get("alpha"), "seed": r.get("seed"), "sweep": r.get("sweep"),
                         "block_position": t["block_position"], "block_offset": t.get("block_offset"),
                         "trial_seed": t.get("seed"),
                         "place_position": t.get("place_position"), "taught": bool(t["taught"]),
                         "place_taught": t.get("place_taught"), "success": bool(t["success"]),
                         "distance_px": (t.get("attention") or {}).get("mean_object_distance_px"),
                         "jitter_px": (t.get("attention") or {}).get("mean_jitter_px"),
                         "outcome": t.get("outcome"), "sheet_offset_m": t.get("sheet_offset_m"),
                         "sheet_dx_m": dx, "sheet_dy_m": dy, "grip_dx_m": gx, "grip_dy_m": gy,
                         "pooled": bool(r.get("ensemble")),
                         "protocol": protocol, "labelled": protocol and _named(t["block_position"])})
    return pd.DataFrame(rows)


def _rate(s: pd.Series) -> tuple[Optional[float], str, int]:
    k, n = int(s.sum()), int(len(s))
    if n == 0:
        return None, "", 0
    lo, hi = wilson(k, n)
    return 100 * k / n, f"{100 * lo:.1f}-{100 * hi:.1f}", n


def _cell(s: pd.Series) -> dict:
    p, ci, n = _rate(s)
    hw = 100 * normal_halfwidth(int(s.sum()), n) if n else None
    return {"rate": p, "wilson99": ci, "paper_style": f"{p:.1f} +- {hw:.1f}" if n else "", "n": n}


def _taught_untaught_all(m: pd.DataFrame) -> dict:
    t, u, a = _cell(m[m.taught].success), _cell(m[~m.taught].success), _cell(m.success)
    return {"taught_%": t["rate"], "untaught_%": u["rate"], "all_%": a["rate"], "all_99%_wilson": a["wilson99"],
            "all_99%_paper_style": a["paper_style"], "n": a["n"]}


def table1(df: pd.DataFrame) -> pd.DataFrame:
    d = _paper_alpha(df[(df.task == "picking") & (df.situation == "default") & df.labelled])
    rows = []
    for model in ["softmax_lstm", "dsae_lstm", "mrae", "span"]:
        m = d[d.model == model]
        if m.empty:
            continue
        pt = paper.TABLE1[model]
        rows.append({"model": model, **_taught_untaught_all(m),
                     "paper_taught_%": pt[0], "paper_untaught_%": pt[1], "paper_all_99%": pt[3]})
    return pd.DataFrame(rows)


def table2(df: pd.DataFrame) -> pd.DataFrame:
    d = _paper_alpha(df[(df.task == "picking") & (df.model == "span") & df.labelled])
    rows = []
    for sit in PAPER_SITUATIONS:
        m = d[d.situation == sit]
        if m.empty:
            continue
        pt = paper.TABLE2[sit]
        rows.append({"situation": f"{paper.SITUATION_ROMAN[sit]} {sit}", **_taught_untaught_all(m),
                     "paper_taught_%": pt[0], "paper_untaught_%": pt[1], "paper_all_99%": pt[3]})
    return pd.DataFrame(rows)


def table3(df: pd.DataFrame) -> pd.DataFrame:
    d = _paper_alpha(df[(df.task == "pick_place") & (df.model == "span") & df.labelled])
    rows = []
    for sit in PAPER_SITUATIONS:
        m = d[d.situation == sit]
        if m.empty:
            continue
        row = {"situation": f"{paper.SITUATION_ROMAN[sit]} {sit}"}
        for name, bt, pt_ in (("taught_to_taught", True, True), ("taught_to_untaught", True, False),
                              ("untaught_to_taught", False, True), ("untaught_to_untaught", False, False)):
            row[f"{name}_%"] = _cell(m[(m.taught == bt) & (m.place_taught == pt_)].success)["rate"]
        a = _cell(m.success)
        p = paper.TABLE3[sit]
        row.update({"all_%": a["rate"], "all_99%_wilson": a["wilson99"], "all_99%_paper_style": a["paper_style"],
                    "n": a["n"], "paper_t2t_%": p[0], "paper_t2u_%": p[1], "paper_u2t_%": p[2], "paper_u2u_%": p[3],
                    "paper_all_99%": p[5]})
        rows.append(row)
    return pd.DataFrame(rows)


def _single_nets(d: pd.DataFrame) -> pd.DataFrame:
    """Per model, the single nets' trials where pooled nets' (table2_pool, table3_pool) are there too:
    a pool is a row of its own, aggregated from its sweep alone."""
    if d.empty or "pooled" not in d:
        return d
    mixed = d.groupby("model").pooled.transform(lambda p: p.any() and not p.all())
    return d[~(mixed & d.pooled)]


def _paper_alpha(d: pd.DataFrame) -> pd.DataFrame:
    """The paper's tables and the genmap use one alpha per model (1.0 where present; the
    baselines, which have no point loss, record 0), so an alpha sweep's jobs in the same
    directory do not pool into their rows; nor do the trials of pooled nets (eval.ensemble) when single
    nets' are there too."""
    d = _single_nets(d)
    if d.empty or "alpha" not in d or d.alpha.isna().all():
        return d
    parts = []
    for _, m in d.groupby("model", sort=False):
        alphas = m.alpha.dropna().unique().tolist()
        keep = 1.0 if 1.0 in alphas else (sorted(alphas)[0] if alphas else None)
        parts.append(m if keep is None else m[m.alpha == keep])
    return pd.concat(parts)


def alpha_table(df: pd.DataFrame) -> pd.DataFrame:
    d = _single_nets(df[(df.task == "picking") & (df.model == "span") & (df.situation == "default") & df.labelled])
    rows = []
    for alpha, m in d.groupby("alpha"):
        a = _cell(m.success)
        rows.append({"alpha": alpha, "taught_%": _cell(m[m.taught].success)["rate"],
                     "untaught_%": _cell(m[~m.taught].success)["rate"], "all_%": a["rate"],
                     "all_99%_wilson": a["wilson99"], "n": a["n"],
                     "point_to_object_px": m.distance_px.mean(), "point_jitter_px": m.jitter_px.mean()})
    return pd.DataFrame(rows)


def genmap_table(df: pd.DataFrame) -> pd.DataFrame:
    d = _paper_alpha(df[(df.task == "picking") & (df.situation == "default")])
    if (~d.protocol).any():  # a map's own trials, not Table I's at A..E beside them
        d = d[~d.protocol]
    if d.empty:
        return pd.DataFrame()
    g = d.groupby(["model", "block_offset"]).success.agg(["sum", "count"]).reset_index()
    g["rate_%"] = 100 * g["sum"] / g["count"]
    g["block_offset"] = (100 * g["block_offset"]).round(1)
    return g.rename(columns={"sum": "k", "count": "n", "block_offset": "offset_cm"})


def outcomes_table(df: pd.DataFrame) -> pd.DataFrame:
    """How the trials ended (eval/outcome.py), per task, model, situation and block position, in
    % of trials: where a policy fails, not only how often. Results made before outcomes were
    recorded have none and are left out."""
    if "outcome" not in df or df.outcome.isna().all():
        return pd.DataFrame()
    d = _paper_alpha(df[df.outcome.notna() & df.labelled])
    rows, present = [], [name for name in outcome.OUTCOMES if name in set(d.outcome)]
    for keys, m in _in_paper_order(d.groupby(["task", "model", "situation", "seed"], sort=False, dropna=False)):
        for block, b in [("all", m), *sorted(m.groupby("block_position"))]:
            shares = b.outcome.value_counts(normalize=True)
            rows.append({**dict(zip(["task", "model", "situation", "seed"], keys)), "block_position": block,
                         **{f"{name}_%": 100 * float(shares.get(name, 0.0)) for name in present}, "n": len(b)})
    return pd.DataFrame(rows)


def _in_paper_order(groups) -> list:
    """Groups keyed (task, model, situation, seed, ...) sorted with the situations in the paper's
    order (others after them) and seeds that may be missing (NaN) compared as text."""
    order = {name: i for i, name in enumerate(PAPER_SITUATIONS)}
    return sorted(groups, key=lambda g: (g[0][0], g[0][1], order.get(g[0][2], len(order)), str(g[0][3]), *g[0][4:]))


def placement_table(df: pd.DataFrame) -> pd.DataFrame:
    """Where pick-and-place sets the block down, per block and place: the median offset of the
    block's end from the sheet's centre over the trials that lifted it (cm; `along` the A..E line,
    + towards E; `across` it, + away from the arm). A success rate says a combination fails; this
    says whether its blocks land one slot off, and whether the offset follows the place or the
    block's start. `grip_cm`, the hand's median offset along the block from its centre at the lift
    (+ towards E), says whether a block lands off because it was held at its end: it then lands
    about -grip_cm from where the hand let go. Results made before offsets (or grips) were recorded
    have none and are left out (the grip column too)."""
    if "sheet_dy_m" not in df or df.sheet_dy_m.isna().all():
        return pd.DataFrame()
    d = _paper_alpha(df[(df.task == "pick_place") & df.labelled & df.place_position.notna()])
    rows = []
    keys = ["task", "model", "situation", "seed", "block_position", "place_position"]
    grips = "grip_dy_m" in d and d.grip_dy_m.notna().any()
    for k, m in _in_paper_order(d.groupby(keys, sort=False, dropna=False)):
        lifted = m[(m.outcome != "not_lifted") & m.sheet_dy_m.notna()]
        row = {**dict(zip(keys, k)), "n": len(m), "success_%": 100 * float(m.success.mean()),
               "lifted_%": 100 * len(lifted) / len(m),
               "along_cm": 100 * float(lifted.sheet_dy_m.median()) if len(lifted) else None,
               "across_cm": 100 * float(lifted.sheet_dx_m.median()) if len(lifted) else None}
        if grips:
            held = lifted.grip_dy_m.dropna()
            row["grip_cm"] = 100 * float(held.median()) if len(held) else None
        rows.append(row)
    return pd.DataFrame(rows)


TABLES = {"table1": table1, "table2": table2, "table3": table3, "alpha": alpha_table, "genmap": genmap_table, "outcomes": outcomes_table,
          "placement": placement_table}


def table_names(names: Optional[Iterable[str]]) -> list[str]:
    """`tables=`: None or "all" = every kind the results fill; else a subset of TABLES, so that
    aggregating one sweep (e.g. Table II's jobs, which also fill a Table I row and an alpha row)
    writes only that sweep's table."""
    if names is None or names == "all":
        return list(TABLES)
    names = [names] if isinstance(names, str) else list(names)
    unknown = [n for n in names if n not in TABLES]
    if unknown or not names:
        raise ValueError(f"tables={names}: unknown table kind(s) {unknown}; choose from {list(TABLES)} or 'all'")
    return names


def write_tables(df: pd.DataFrame, out: Path, names: Optional[Iterable[str]] = None) -> dict[str, Path]:
    out.mkdir(parents=True, exist_ok=True)
    written = {}
    for name in table_names(names):
        fn = TABLES[name]
        t = fn(df) if not df.empty else pd.DataFrame()
        if t.empty:
            continue
        io.write_bytes(out / f"{name}.csv", t.to_csv(index=False).encode())
        io.write_bytes(out / f"{name}.md", (t.to_markdown(index=False, floatfmt=".1f") + "\n").encode())
        written[name] = out / f"{name}.md"
    return written


def write_figures(df: pd.DataFrame, out: Path) -> dict[str, Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    figs = {}
    d = _single_nets(df[(df.task == "picking") & (df.situation == "default") & df.labelled])
    if not d.empty:
        g = d.groupby(["model", "block_position"]).success.mean().unstack(0) * 100
        ax = g.plot(kind="bar", figsize=(6, 3.5), rot=0)
        ax.set_ylabel("success %")
        ax.set_title("Picking: success per block position (taught A, C, E)")
        figs["per_position"] = _save(ax.figure, out / "success_per_position.png")
    gm = genmap_table(df)
    if not gm.empty and gm.offset_cm.nunique() > 5:
        fig, ax = plt.subplots(figsize=(6, 3.5))
        for model, m in gm.groupby("model"):
            ax.plot(m.offset_cm, m["rate_%"], "o-", label=model, ms=3)
        for x in (-18, 0, 18):
            ax.axvline(x, color="k", lw=0.5, ls=":")
        ax.set_xlabel("block offset from C (cm); dotted = taught A, C, E")
        ax.set_ylabel("success %")
        ax.legend(fontsize=8)
        figs["genmap"] = _save(fig, out / "genmap.png")
    at = alpha_table(df) if not df.empty else pd.DataFrame()
    if len(at) > 1:
        fig, ax = plt.subplots(figsize=(5, 3.5))
        ax.plot(at.alpha.astype(float), at.point_jitter_px, "o-", label="jitter (px)")
        ax.plot(at.alpha.astype(float), at.point_to_object_px, "s-", label="point-object distance (px)")
        ax.set_xscale("symlog", linthresh=0.1)
        ax.set_xlabel("alpha")
        ax2 = ax.twinx()
        ax2.plot(at.alpha.astype(float), at["all_%"], "k^--", label="success %")
        ax2.set_ylabel("success %")
        ax.legend(fontsize=8, loc="upper left")
        figs["alpha"] = _save(fig, out / "alpha_stability.png")
    grid = place_grids(df)
    if grid:
        figs["place_grid"] = _save(_draw_place_grids(grid), out / "place_grid.png")
    return figs


def place_grids(df: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """Pick-and-place success (%) per block (rows) and place (columns), one grid per situation:
    Table III's four categories pool these cells, the grid shows which combinations fail."""
    d = _single_nets(df[(df.task == "pick_place") & df.labelled & df.place_position.notna()])
    grids = {sit: (m.groupby(["block_position", "place_position"]).success.mean().unstack() * 100)
             for sit, m in d.groupby("situation")}
    order = [s for s in PAPER_SITUATIONS if s in grids] + sorted(set(grids) - set(PAPER_SITUATIONS))
    return {s: grids[s] for s in order}


def _draw_place_grids(grids: dict[str, pd.DataFrame]):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(grids), figsize=(2.6 * len(grids), 2.8), squeeze=False)
    for ax, (sit, g) in zip(axes[0], grids.items()):
        ax.imshow(g.values, vmin=0, vmax=100, cmap="viridis")
        ax.set_xticks(range(g.shape[1]), g.columns)
        ax.set_yticks(range(g.shape[0]), g.index)
        for (i, j), v in np.ndenumerate(g.values):
            ax.text(j, i, f"{v:.0f}", ha="center", va="center", fontsize=7, color="w" if v < 60 else "k")
        ax.set_title(sit, fontsize=9)
        ax.set_xlabel("place")
    axes[0][0].set_ylabel("block")
    fig.suptitle("Pick-and-place success % per block and place (taught A, C, E)", fontsize=9)
    return fig


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    with io.atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def aggregate(roots: list[str], out: Path, figures: bool = True, tables: Optional[Iterable[str]] = None) -> dict:
    names = table_names(tables)  # a bad name fails before anything is read or written
    results, bad = find_results(roots)
    for path, why in bad:
        print(f"[spanexp-aggregate] skipped {path}: {why}", file=sys.stderr)
    df = trials_frame(results)
    written = write_tables(df, out / "tables", names)
    figs = write_figures(df, out / "figures") if figures and not df.empty else {}
    return {"results": len(results), "skipped": bad, "tables": written, "figures": figs}
