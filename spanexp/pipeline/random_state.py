"""The process-wide random streams (torch, NumPy, Python), kept in every checkpoint.

Lightning restores weights, optimiser, schedule and epoch on a resume but not these: the
input noise and patches would be drawn afresh from the seed, and a training killed and re-run
would end with other weights than an uninterrupted one (results/README.md, session 22).
"""
from __future__ import annotations

import random
from typing import Any

import numpy as np
import torch
from lightning.pytorch.callbacks import Callback


class RandomState(Callback):
    """Saves the global random states with each checkpoint and sets them back on a resume.

    Tensors and plain numbers only, so that a checkpoint still loads with `weights_only=True`."""

    def state_dict(self) -> dict[str, Any]:
        _, keys, pos, has_gauss, cached = np.random.get_state()
        return {"torch": torch.get_rng_state(), "python": random.getstate(),
                "numpy": {"keys": torch.from_numpy(keys.astype(np.int64)), "pos": int(pos),
                          "has_gauss": int(has_gauss), "cached_gaussian": float(cached)}}

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        torch.set_rng_state(state_dict["torch"])
        version, internal, gauss_next = state_dict["python"]
        random.setstate((version, tuple(internal), gauss_next))
        n = state_dict["numpy"]
        np.random.set_state(("MT19937", n["keys"].numpy().astype(np.uint32), n["pos"], n["has_gauss"],
                             n["cached_gaussian"]))
