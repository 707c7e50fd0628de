"""Two 1-thread training jobs at once against one 2-thread job, measured side by side in one run.

    python benchmarks/parallel_jobs.py [--reps 3]

A sweep on 2 cores can run its jobs one after another with 2 torch threads each (the default
launcher) or two at a time with 1 thread each (`hydra/launcher=local threads=one`). Which gives
more trainings per hour depends on how well one small-conv training pass uses a second thread,
so this measures it: the default SPAN training pass of benchmarks/train_step.py (12 x 100 frames,
batch 4), `--reps` passes per job, (a) one job with 2 threads, (b) one job with 1 thread alone,
(c) two 1-thread jobs started together. Rates count every pass but each job's first (start-up,
warm-up).

Last line: `throughput_two_jobs_vs_one: <x>` (passes per second of (c) over (a)); above 1 means
two 1-thread jobs at once finish a sweep's trainings sooner.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

STEP = Path(__file__).with_name("train_step.py")


def launch(threads: int, reps: int) -> subprocess.Popen:
    cmd = [sys.executable, str(STEP), "--variant", "default", "--threads", str(threads), "--reps", str(reps)]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)


def finish(procs: list[subprocess.Popen]) -> list[dict]:
    rows = []
    for proc in procs:
        out, _ = proc.communicate()
        if proc.returncode:
            raise SystemExit(f"a benchmark job failed (exit {proc.returncode}); run {STEP} --variant default to see why")
        rows.append(json.loads(out.strip().splitlines()[-1]))
    return rows


def timed(threads: int, jobs: int, reps: int) -> tuple[float, list[dict]]:
    start = time.perf_counter()
    rows = finish([launch(threads, reps) for _ in range(jobs)])
    return time.perf_counter() - start, rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--reps", type=int, default=3, help="training passes per job (at least 2)")
    args = parser.parse_args()
    if args.reps < 2:
        parser.error(f"--reps {args.reps}: the first pass of each job is warm-up, so use --reps 2 or more")
    results = {}
    for name, threads, jobs in (("one_job_2_threads", 2, 1), ("one_job_1_thread", 1, 1), ("two_jobs_1_thread", 1, 2)):
        wall, rows = timed(threads, jobs, args.reps)
        # passes after the first, so process start-up and warm-up stay out of the rate
        steady = [row["all_seconds"][1:] for row in rows]
        results[name] = sum(len(s) / sum(s) for s in steady)
        per_pass = [[round(t, 2) for t in row["all_seconds"]] for row in rows]
        print(f"{name:<18} {results[name]:.3f} passes/s (wall {wall:5.1f} s; seconds per pass, per job: {per_pass})",
              flush=True)
    print(f"throughput_two_jobs_vs_one: {results['two_jobs_1_thread'] / results['one_job_2_threads']:.2f}")


if __name__ == "__main__":
    main()
