"""`auto` precision: bfloat16 autocast on a CPU with bfloat16 units, float32 on one without.

On a CPU with AMX-BF16 or AVX512-BF16, bfloat16 autocast makes a SPAN training pass 2-4x faster
than float32. On one without them (AVX2 only) oneDNN emulates bfloat16 and the same pass runs
about 10x slower than the float32 default path, the closed-loop step 6x (benchmarks/train_step.py;
results/README.md, session 25), so a fixed `bf16-mixed` made such a machine train for more than a
day. `auto` resolves before any cache key is made, so a CPU with the units keeps the key of every
training made with `bf16-mixed`, and a CPU without them makes (and keys) float32 trainings of its own.
"""
from __future__ import annotations

import functools
import platform
from pathlib import Path
from typing import Iterable, Optional

BF16_UNITS = ("amx_bf16", "avx512_bf16")
EVAL_VALUES = ("auto", "bf16", "fp32")   # eval.precision (the policy's autocast)


@functools.lru_cache(maxsize=1)
def cpu_info() -> tuple[str, frozenset[str]]:
    """This CPU's model name and feature flags (from /proc/cpuinfo; none where it is absent)."""
    model, flags = platform.processor(), frozenset()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            name, _, value = line.partition(":")
            if name.strip() == "model name":
                model = value.strip()
            elif name.strip() == "flags":
                flags = frozenset(value.split())
                break
    except OSError:
        pass
    return model, flags


def native_bf16(flags: Optional[Iterable[str]] = None) -> bool:
    """Whether the CPU (or the given flags) computes bfloat16 in hardware."""
    flags = cpu_info()[1] if flags is None else set(flags)
    return any(unit in flags for unit in BF16_UNITS)


def train_precision(value: str, flags: Optional[Iterable[str]] = None) -> str:
    """trainer.precision as Lightning takes it: `auto` -> bf16-mixed or 32-true; any other
    value (Lightning's own names) passes through for Lightning to check."""
    value = str(value)
    if value != "auto":
        return value
    return "bf16-mixed" if native_bf16(flags) else "32-true"


def eval_precision(value: str, flags: Optional[Iterable[str]] = None,
                   trained: Optional[Iterable[Optional[str]]] = None) -> str:
    """eval.precision as the policy takes it: `auto` -> bf16 on a CPU with bfloat16 units, else fp32;
    and fp32 for nets that were trained in float32 (`trained`: each net's trainer.precision, None
    where unknown), so that a float32 checkpoint made on another CPU is evaluated as it was
    selected and as its committed rows were, not in bfloat16 (results/README.md, session 50)."""
    value = str(value)
    if value not in EVAL_VALUES:
        raise ValueError(f"eval.precision={value!r}: use {', '.join(EVAL_VALUES)} "
                         "(auto = bf16 on a CPU with bfloat16 units for nets trained in bf16, else fp32)")
    if value != "auto":
        return value
    if any(t is not None and not str(t).startswith("bf16") for t in trained or ()):
        return "fp32"
    return "bf16" if native_bf16(flags) else "fp32"
