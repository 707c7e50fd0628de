"""Kill a small sweep at random points N times, resume it, compare with an uninterrupted run.

    python benchmarks/kill_resume.py --kills 3

The sweep: spanexp-run over two models (tiny demos, a short training, a few trials), launched
sequentially. Each kill is a SIGKILL of the whole launcher process group at a random moment.
Prints kills, resumes, results that differ from the uninterrupted run (training resumed from a
checkpoint need not be bit-identical), and lost or corrupt artefacts; last line
`lost_or_corrupt: <count>` (must be 0).
"""
from __future__ import annotations

import argparse
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

ARGS = ["-m", "model=span,softmax_lstm", "task.demos.per_position=1", "trainer=smoke", "trainer.max_epochs=6",
        "selection=off", "preview=false", "logger=none", "eval.positions=[A,B,C]", "eval.trials_per_position=2",
        "eval.videos=false"]


def launch(root: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "spanexp.run", *ARGS, f"paths.root={root}",
                             f"hydra.sweep.dir={root}/multirun/bench"], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)


def outcomes(root: Path) -> dict[str, list]:
    out = {}
    for path in sorted((root / "runs" / "eval").rglob("result.json")):
        r = json.loads(path.read_text())
        out[r["model"]] = [t["success"] for t in r["trials"]]
    return out


def audit(root: Path) -> int:
    """Count artefacts that fail to load or fail their checksum."""
    from spanexp.data import dataset as ds
    from spanexp.models.registry import load_checkpoint
    from spanexp.pipeline.train import _verify

    bad = 0
    for manifest in root.rglob(ds.MANIFEST):
        d = ds.open_dataset(manifest.parent)
        for i in range(len(d)):
            try:
                d.episode(i)
            except Exception:
                bad += 1
    for ckpt in root.rglob("model.ckpt"):
        try:
            _verify(ckpt, ckpt.parent)
            load_checkpoint(str(ckpt))
        except Exception:
            bad += 1
    for res in root.rglob("result.json"):
        try:
            json.loads(res.read_text())["trials"]
        except Exception:
            bad += 1
    bad += len(list(root.rglob("*.tmp")))
    return bad


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kills", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    with tempfile.TemporaryDirectory() as a, tempfile.TemporaryDirectory() as b:
        clean, killed = Path(a), Path(b)
        start = time.perf_counter()
        launch(clean).wait()
        full = time.perf_counter() - start
        kills = resumes = 0
        # Each resume has less left to do, so kill early enough to land: U(1 s, half the full run).
        for _ in range(3 * args.kills):
            if kills == args.kills:
                break
            proc = launch(killed)
            time.sleep(rng.uniform(1.0, 0.5 * full))
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                kills += 1
            proc.wait()
            resumes += 1
        launch(killed).wait()
        ref, got = outcomes(clean), outcomes(killed)
        lost = len(set(ref) - set(got))
        differing = sum(ref[k] != got.get(k) for k in ref if k in got)
        corrupt = audit(killed)
        print(f"uninterrupted sweep: {full:.1f} s, {len(ref)} results")
        print(f"kills: {kills}  resumes: {resumes}  results: {len(got)}  differing: {differing}")
        print(f"lost: {lost}  corrupt: {corrupt}")
        print(f"lost_or_corrupt: {lost + corrupt}")


if __name__ == "__main__":
    main()
