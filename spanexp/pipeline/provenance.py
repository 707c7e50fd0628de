"""What a result file records so that anyone can rerun it: command, overrides, commit, versions."""
from __future__ import annotations

import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path

from ..models.precision import cpu_info

PACKAGES = ("torch", "lightning", "mujoco", "dm-control", "hydra-core", "omegaconf", "numpy", "pandas", "spanexp")
ROOT = Path(__file__).resolve().parents[2]


def git_commit() -> dict:
    def run(*args: str) -> str:
        try:
            return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, timeout=10).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""

    return {"commit": run("rev-parse", "HEAD") or None, "dirty": bool(run("status", "--porcelain", "--untracked-files=no"))}


def versions() -> dict:
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


# The vector units that decide which kernels oneDNN runs: the same config and seed train to other
# bits on a CPU with another set of them, or at another thread count (results/README.md, session 23).
ISA_FLAGS = ("avx2", "avx512f", "avx512_bf16", "avx512_fp16", "amx_bf16", "amx_tile")


def machine() -> dict:
    """The CPU, recorded beside each training (with its thread count) and each result."""
    import torch

    model, flags = cpu_info()
    return {"cpu": model, "isa": [f for f in ISA_FLAGS if f in flags],
            "capability": torch.backends.cpu.get_cpu_capability()}


def overrides() -> list[str]:
    try:
        from hydra.core.hydra_config import HydraConfig

        return list(HydraConfig.get().overrides.task)
    except (ValueError, ImportError):
        return []


def command() -> str:
    return " ".join([Path(sys.argv[0]).name, *sys.argv[1:]])
