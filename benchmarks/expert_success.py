"""Expert success per task x situation: 10 trials per position (per block/place combination).

    python benchmarks/expert_success.py [--trials 10] [--workers 2]

Last line: `min_success: <fraction>` (target >= 0.98).
"""
from __future__ import annotations

import argparse
import itertools
import multiprocessing as mp
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

CONF = Path(__file__).resolve().parents[1] / "conf"
SITUATIONS = ("default", "dark", "background", "obstacles")


def run_cell(args: tuple[str, str, int]) -> tuple[str, str, int, int]:
    from spanexp.pipeline import specs
    from spanexp.sim import layout
    from spanexp.sim.expert import Expert
    from spanexp.sim.env import make_env
    from spanexp.sim.tasks import Trial

    task_name, situation_name, trials = args
    task = specs.task_spec(OmegaConf.load(CONF / "task" / f"{task_name}.yaml"))
    situation = specs.situation(OmegaConf.load(CONF / "situation" / f"{situation_name}.yaml"))
    env = make_env(task, situation)
    expert = Expert(env.physics.model.ptr, task.episode_steps)
    places = layout.LABELS if task.with_sheet else (None,)
    ok = n = 0
    for (block, place), k in itertools.product(itertools.product(layout.LABELS, places), range(trials)):
        seed = 10_000 + n
        env.reset(Trial(layout.resolve(block), layout.resolve(place) if place else None), seed)
        expert.reset(env.task.block_xy, env.task.sheet_xy if task.with_sheet else None, np.random.default_rng(seed))
        for step in range(task.episode_steps - 1):
            env.step(expert.act(step))
        ok += env.success()
        n += 1
    env.close()
    return task_name, situation_name, ok, n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--trials", type=int, default=10, help="trials per position / combination")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    cells = [(t, s, args.trials) for t in ("picking", "pick_place") for s in SITUATIONS]
    start = time.perf_counter()
    with mp.get_context("spawn").Pool(args.workers) as pool:
        rows = pool.map(run_cell, cells)
    print(f"{'task':<12}{'situation':<12}{'success':>10}{'rate':>8}")
    for task, sit, ok, n in rows:
        print(f"{task:<12}{sit:<12}{f'{ok}/{n}':>10}{ok / n:>8.3f}")
    print(f"wall_s: {time.perf_counter() - start:.1f}")
    print(f"min_success: {min(ok / n for _, _, ok, n in rows):.4f}")


if __name__ == "__main__":
    main()
