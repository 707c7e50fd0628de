"""Demo collection throughput at 64x64 on one core (the real collection path, written to disk).

    python benchmarks/collect_throughput.py [--episodes 30]

Last line: `episodes_per_min_per_core: <number>` (target >= 100).
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=30)
    args = parser.parse_args()
    os.environ.setdefault("MUJOCO_GL", "egl")
    from spanexp.data.collect import CollectSpec, collect, record_episode
    from spanexp.sim.situation import Situation
    from spanexp.sim.tasks import TaskSpec

    per = max(1, args.episodes // 3)
    rows = []
    for task in ("picking", "pick_place"):
        spec = CollectSpec(TaskSpec(task), Situation(), per_position=per if task == "picking" else max(1, per // 3))
        record_episode(spec, 0, spec.trials()[0])  # warm-up: compile the model, open the GL context
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            d = collect(spec, Path(tmp) / "ds", n_workers=1, progress=False)
            seconds = time.perf_counter() - start
        rate = len(d) / seconds * 60
        rows.append(rate)
        print(f"{task:<12} episodes: {len(d):>4}  seconds: {seconds:6.2f}  episodes/min (1 core): {rate:7.1f}")
    print(f"episodes_per_min_per_core: {min(rows):.1f}")


if __name__ == "__main__":
    main()
