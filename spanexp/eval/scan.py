"""Where does a block-coloured object pull a picking net's block points? One object at a time.

The obstacles scene has two yellow objects at two fixed places, so its row says whether those two
places happen to be ones the net is sensitive to (results/README.md, session 34). This scan asks
the wider question: a yellow sphere or cylinder (the obstacles' own) stands alone at each of 14
places, 12 cm in front of the block row and 12 cm behind it, and for each the encoder reads the
still expert's demo of every block position in the default scene and with the object. Only the
points that read the block count: those whose mean default-scene position over the steps lies
within `BLOCK_RADIUS_PX` of the block's image position (a hand point's shift is the hand's
business). A place counts as pulling when it moves some block point by more than the threshold.

    python -m spanexp.eval.probe <model.ckpt> --scan [--point-shift 45] [--scan-threshold 10]
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

YELLOW = (0.95, 0.80, 0.05, 1.0)  # the block's colour, as the obstacles' cylinder and sphere
SPHERE = ("sphere", (0.022,))
CYLINDER = ("cylinder", (0.02, 0.03))
ROWS_X = (0.38, 0.62)  # m: 12 cm in front of the block row (0.50) and behind it
COLUMNS_Y = (-0.27, -0.18, -0.09, 0.0, 0.09, 0.18, 0.27)
BLOCK_RADIUS_PX = 8.0


@dataclass(frozen=True)
class Place:
    shape: str
    size: tuple[float, ...]
    pos: tuple[float, float]


def scan_places() -> list[Place]:
    """Session 34's 14 places and shapes: along each row, two spheres, then two cylinders, and so on."""
    spots = [(x, y) for x in ROWS_X for y in COLUMNS_Y]
    return [Place(*(SPHERE if i % 4 < 2 else CYLINDER), spot) for i, spot in enumerate(spots)]


def scan_table(ckpt: Path, pairs=("A", "B", "C", "D", "E"), until: int = 45, seed: int = 0) -> list[dict]:
    """Per place: the largest shift (px) of a block point over `pairs`, and where it was."""
    import torch

    from ..data.collect import CollectSpec, record_episode
    from ..models.registry import load_trained
    from ..sim.env import make_env, project
    from ..sim.situation import Distractor, Situation
    from .probe import _net_on_demo, _probe_task, _still_config, _trial

    torch.set_num_threads(1)
    module, meta = load_trained(str(ckpt))
    if meta.get("task", {}).get("name", "picking") != "picking":
        raise ValueError(f"{ckpt}: --scan is for picking models (the block's points; a pick_place net has a sheet too)")
    task = _probe_task(meta, "picking")
    env = make_env(task, Situation())

    def points(scene, trial):
        demo = record_episode(CollectSpec(task, scene, expert=_still_config(), seed=seed), 0, trial)
        out = _net_on_demo(module, demo.images[:until], demo.joints[:until])
        if "enc_points" not in out:
            raise ValueError(f"{ckpt}: a {meta['model']['name']} model has no attention points to scan")
        return out["enc_points"][0].numpy() * task.image_size, demo.extras["block_pos"][0]

    base = {}
    for pair in pairs:
        pts, block = points(Situation(), _trial(pair, task))
        env.reset(_trial(pair, task), seed=seed)
        block_px = project(env.physics, block[None], task.image_size)[0]
        mean = pts.mean(0)
        base[pair] = (pts, np.flatnonzero(np.linalg.norm(mean - block_px, axis=1) <= BLOCK_RADIUS_PX))
    env.close()
    rows = []
    for place in scan_places():
        scene = Situation(name="scan", distractors=(Distractor(place.shape, YELLOW, place.pos, place.size),))
        best = {"shift_px": 0.0, "pair": None, "point": None}
        for pair in pairs:
            pts0, block_points = base[pair]
            shift = np.linalg.norm((points(scene, _trial(pair, task))[0] - pts0).mean(0), axis=1)
            for k in block_points:
                if shift[k] > best["shift_px"]:
                    best = {"shift_px": float(shift[k]), "pair": pair, "point": int(k)}
        rows.append({"shape": place.shape, "pos": place.pos, **best})
    rows.append({"block_points": {pair: base[pair][1].tolist() for pair in pairs}})
    return rows


def print_scan(rows: list[dict], threshold: float) -> None:
    *places, found = rows
    print("block points (default scene, within "
          f"{BLOCK_RADIUS_PX:.0f} px of the block): " + "  ".join(f"{p}: {v}" for p, v in found["block_points"].items()))
    for r in places:
        where = f"p{r['point']} at {r['pair']}" if r["pair"] else "-"
        flag = "  > threshold" if r["shift_px"] > threshold else ""
        print(f"{r['shape']:>8} at ({r['pos'][0]:.2f}, {r['pos'][1]:+.2f}): largest block-point shift "
              f"{r['shift_px']:5.1f} px ({where}){flag}")
    hits = [r for r in places if r["shift_px"] > threshold]
    top = max(places, key=lambda r: r["shift_px"])
    print(f"places moving a block point more than {threshold:g} px: {len(hits)} of {len(places)}; "
          f"largest {top['shift_px']:.1f} px ({top['shape']} at ({top['pos'][0]:.2f}, {top['pos'][1]:+.2f}))")
