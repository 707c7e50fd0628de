"""SPAN training cost on this CPU, measured side by side in one run.

    python benchmarks/train_step.py [--threads 2] [--batch 4] [--reps 2]

One pass = one epoch over 12 sequences x 100 steps of 64x64 images at the batch size.
Variants, each in a fresh process (so peak RSS is its own):
  stepwise_fp32    one call per time step (as a closed-loop controller runs it), fp32: the reference
  batched_fp32     encoders/decoders over all frames of the batch at once, fp32
  batched_bf16     the same under torch.autocast("cpu", bfloat16)
  default          the path spanexp-train uses (model/span.yaml + trainer/default.yaml; its
                   precision `auto` is bf16 on a CPU with AMX/AVX512-BF16, else fp32)
Then one closed-loop step: ModelPolicy.act (batch 1, 1 thread), fp32 and bf16 (eval.precision=auto picks one),
and the arithmetic behind the ratios: the pass's FLOPs (torch's FlopCounterMode, forward and
backward), the rate each variant reached, and this CPU's matmul ceiling in fp32 and bf16 at the
same thread count, so the rate a 4x speedup would need can be read against what the CPU can do.

Last three lines: `speedup_vs_stepwise: <x>`, `peak_mb: <MB>`, `step_ms: <ms>` (of the default path).
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from spanexp.models.precision import cpu_info, eval_precision, train_precision  # noqa: E402


def one_variant(name: str, threads: int, batch: int, reps: int) -> dict:
    import torch
    from omegaconf import OmegaConf

    torch.set_num_threads(threads)
    torch.manual_seed(0)
    trainer = OmegaConf.load(ROOT / "conf/trainer/default.yaml")
    module = _module()
    if name != "default":
        module.chunk, module.channels_last = 0, False
        module.net.to(memory_format=torch.contiguous_format)
    bf16 = name == "batched_bf16" or (name == "default" and train_precision(trainer.precision) == "bf16-mixed")
    opt = torch.optim.Adam(module.parameters(), lr=1e-3)
    images = torch.randint(0, 256, (12, 100, 64, 64, 3), dtype=torch.uint8)
    joints = torch.rand(12, 100, 8)
    times = []
    for _ in range(reps):
        start = time.perf_counter()
        for b in range(0, 12, batch):
            batch_ = (images[b:b + batch], joints[b:b + batch])
            with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
                if name == "stepwise_fp32":
                    x, y = module._batch(batch_)
                    out = module.net.forward_stepwise(x, y)
                    loss = sum(module.net.loss_terms(out, x, y).values())
                else:
                    loss = module.training_loss(batch_)[0]
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
        times.append(time.perf_counter() - start)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {"variant": name, "seconds": min(times), "all_seconds": times, "peak_mb": peak_mb, "bf16": bf16}


def pass_flops(batch: int) -> float:
    """FLOPs of one pass (12 sequences, forward + backward) as torch counts them."""
    import torch
    from torch.utils.flop_counter import FlopCounterMode

    module = _module()
    images = torch.randint(0, 256, (batch, 100, 64, 64, 3), dtype=torch.uint8)
    joints = torch.rand(batch, 100, 8)
    with FlopCounterMode(display=False) as counter:
        module.training_loss((images, joints))[0].backward()
    return counter.get_total_flops() * 12 / batch


def matmul_gflops(threads: int, dtype: str, n: int = 2048, reps: int = 10, budget_s: float = 5.0) -> float:
    """This CPU's dense-matmul rate: the ceiling no convolution pass here can beat. Stops after
    `budget_s` (an emulated bfloat16 matmul takes seconds each on a CPU without bfloat16 units)."""
    import torch

    torch.set_num_threads(threads)
    a = torch.rand(n, n, dtype=getattr(torch, dtype))
    b = torch.rand(n, n, dtype=getattr(torch, dtype))
    a @ b
    start, done = time.perf_counter(), 0
    while done < reps and (done == 0 or time.perf_counter() - start < budget_s):
        a @ b
        done += 1
    return 2 * n ** 3 * done / (time.perf_counter() - start) / 1e9


def _module():
    from omegaconf import OmegaConf

    from spanexp.models.registry import build_module

    cfg = OmegaConf.load(ROOT / "conf/model/span.yaml")
    cfg.net.joint_dim, cfg.net.image_size, cfg.net.k, cfg.alpha, cfg.ema_decay = 8, 64, 5, 1.0, 0.0
    return build_module(OmegaConf.to_container(cfg))


def step_ms(precision: str, threads: int = 1, steps: int = 300) -> float:
    """One ModelPolicy.act: uint8 frame + joints in, de-normalised joint targets out."""
    import numpy as np
    import torch

    from spanexp.policy.model_policy import ModelPolicy

    torch.set_num_threads(threads)
    module = _module()
    module.set_bounds(np.stack([np.zeros(8), np.ones(8)]))
    policy = ModelPolicy(module, precision=precision)
    policy.reset()
    image = np.random.default_rng(0).integers(0, 256, (64, 64, 3), dtype=np.uint8)
    joints = np.full(8, 0.5)
    for _ in range(30):
        policy.act(image, joints)
    start = time.perf_counter()
    for _ in range(steps):
        policy.act(image, joints)
    return (time.perf_counter() - start) / steps * 1000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--batch", type=int, default=4)
    parser.add_argument("--reps", type=int, default=2)
    parser.add_argument("--variant", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.variant:
        print(json.dumps(one_variant(args.variant, args.threads, args.batch, args.reps)))
        return
    rows = []
    for name in ("stepwise_fp32", "batched_fp32", "batched_bf16", "default"):
        cmd = [sys.executable, __file__, "--variant", name, "--threads", str(args.threads),
               "--batch", str(args.batch), "--reps", str(args.reps)]
        out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.strip().splitlines()[-1]
        row = json.loads(out)
        rows.append(row)
        print(f"{name:<14} seconds/pass: {row['seconds']:6.2f}   peak_mb: {row['peak_mb']:7.0f}", flush=True)
    print(f"default path on this CPU ({cpu_info()[0]}): trainer.precision=auto runs {train_precision('auto')}")
    ref = rows[0]["seconds"]
    default = rows[-1]
    for row in rows[1:]:
        print(f"{row['variant']:<14} x{ref / row['seconds']:.2f} vs stepwise_fp32")
    ms32, ms16 = step_ms("fp32"), step_ms("bf16")
    auto = eval_precision("auto")
    ms = ms16 if auto == "bf16" else ms32
    print(f"closed-loop step (ModelPolicy.act, batch 1, 1 thread): fp32 {ms32:.2f} ms, bf16 {ms16:.2f} ms; "
          f"the default (eval.precision=auto) runs {auto} on this CPU")
    flops = pass_flops(args.batch)
    print(f"pass FLOPs (forward + backward, FlopCounterMode): {flops / 1e9:.0f} G")
    for row in rows:
        print(f"{row['variant']:<14} {flops / row['seconds'] / 1e9:6.0f} GFLOP/s")
    print(f"matmul ceiling ({args.threads} threads, 2048^2): fp32 {matmul_gflops(args.threads, 'float32'):.1f} GFLOP/s, "
          f"bf16 {matmul_gflops(args.threads, 'bfloat16'):.1f} GFLOP/s; 4x the step-wise loop needs "
          f"{4 * flops / ref / 1e9:.0f} GFLOP/s")
    print(f"speedup_vs_stepwise: {ref / default['seconds']:.2f}")
    print(f"peak_mb: {default['peak_mb']:.0f}")
    print(f"step_ms: {ms:.2f}")


if __name__ == "__main__":
    main()
