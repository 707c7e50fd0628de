"""A rollout worker's start-up: a checkpoint loaded as a LightningModule against as a bare net.

    python benchmarks/policy_startup.py [--reps 3] [--ckpt results/checkpoints/span-picking-384fa78f2d/model.ckpt]

`spanexp-eval` with eval.n_workers = 2 (its default on 2 cores) spawns fresh processes, and
each builds its policy from the checkpoint. Built through `load_checkpoint` (the training's
LightningModule) a process imports Lightning; through `load_trained` (the net, its name and
its bounds, what a policy reads) it does not. Each rep starts one fresh Python process per
way, alternating, and times imports + load + a first policy step. Both ways must give the
same first joint targets (checked, bit for bit).

Last line: `startup_trained_vs_module: <x>` (the bare net's mean seconds over the module's;
below 1 means the workers start sooner).
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CKPT = ROOT / "results/checkpoints/span-picking-384fa78f2d/model.ckpt"

CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
import numpy as np
from spanexp.models import registry
from spanexp.policy.model_policy import ModelPolicy
load = registry.load_checkpoint if sys.argv[1] == "module" else registry.load_trained
net, meta = load(sys.argv[2])
policy = ModelPolicy(net, precision="fp32")
size = int(meta["model"]["net"].get("image_size", 64))
image = np.full((size, size, 3), 128, np.uint8)
joints = np.asarray(net.joint_bounds.numpy().mean(axis=0), np.float64)
first = policy.act(image, joints)
print(json.dumps({"seconds": time.perf_counter() - t0, "lightning": "lightning" in sys.modules,
                  "first": [float(x) for x in first]}))
"""


def child(way: str, ckpt: Path) -> dict:
    proc = subprocess.run([sys.executable, "-c", CHILD, way, str(ckpt)], capture_output=True, text=True, cwd=ROOT)
    if proc.returncode:
        raise SystemExit(f"the {way} start-up failed (exit {proc.returncode}):\n{proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--reps", type=int, default=3, help="fresh processes per way (alternating)")
    parser.add_argument("--ckpt", type=Path, default=DEFAULT_CKPT, help="a model.ckpt written by spanexp-train")
    args = parser.parse_args()
    if not args.ckpt.is_file():
        raise SystemExit(f"--ckpt {args.ckpt}: no such file; give a model.ckpt written by spanexp-train")
    child("trained", args.ckpt)  # warm the file cache and the .pyc files for both ways
    rows: dict[str, list[dict]] = {"module": [], "trained": []}
    for _ in range(args.reps):
        for way in rows:
            rows[way].append(child(way, args.ckpt))
    if rows["module"][0]["first"] != rows["trained"][0]["first"]:
        raise SystemExit("the two ways gave different first joint targets: the bare net is not the module's net")
    means = {way: statistics.mean(r["seconds"] for r in rs) for way, rs in rows.items()}
    for way, rs in rows.items():
        reps = ", ".join(f"{r['seconds']:.2f}" for r in rs)
        print(f"{way:8s} {means[way]:.2f} s a process (reps: {reps}); "
              f"Lightning imported: {rs[0]['lightning']}")
    print(f"startup_trained_vs_module: {means['trained'] / means['module']:.3f}")


if __name__ == "__main__":
    main()
