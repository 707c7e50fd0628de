"""A trained net as a Policy: normalise with the checkpoint's bounds, step the LSTM, de-normalise."""
from __future__ import annotations

from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np
import torch

from ..data.normalization import denormalize, normalize, to_model_images
from ..models.precision import eval_precision
from ..models.registry import load_trained

if TYPE_CHECKING:  # a training's module (selection) or a loaded net (evaluation): both carry net, name and bounds
    from ..models.module import SequenceModule
    from ..models.trained import TrainedNet


class ModelPolicy:
    """`input_mix` = p mixes the measured joints with the net's own last prediction:
    input = p * measured + (1 - p) * predicted (EIPL's closed-loop trick); 1 = measured only."""

    def __init__(self, module: Union["SequenceModule", "TrainedNet"], input_mix: float = 1.0, precision: str = "auto"):
        if not 0.0 <= input_mix <= 1.0:
            raise ValueError(f"eval.input_mix={input_mix} must lie in [0, 1] (1 = measured joints only)")
        precision = eval_precision(precision)
        if not bool(module.bounds_set):
            raise ValueError("the checkpoint has no joint bounds: it was not trained by spanexp-train")
        self.module = module.eval()
        self.net = module.net
        self.name = module.name
        self.bounds = module.joint_bounds.numpy().astype(np.float64)
        self.input_mix, self.bf16 = input_mix, precision == "bf16"
        self._state = None
        self._prev: Optional[torch.Tensor] = None
        self._info: dict[str, np.ndarray] = {}

    @classmethod
    def from_checkpoint(cls, path: str, **kwargs) -> "ModelPolicy":
        module, _ = load_trained(path)
        return cls(module, **kwargs)

    @property
    def joint_dim(self) -> int:
        return int(self.bounds.shape[1])

    def reset(self, context: Optional[dict[str, Any]] = None) -> None:
        self._state, self._prev, self._info = None, None, {}

    @torch.no_grad()
    def act(self, image: np.ndarray, joints: np.ndarray) -> np.ndarray:
        if joints.shape[-1] != self.joint_dim:
            raise ValueError(f"the policy takes {self.joint_dim} joint values, got {joints.shape[-1]}")
        j = torch.from_numpy(normalize(np.asarray(joints, np.float64), self.bounds).astype(np.float32))[None]
        if self._prev is not None and self.input_mix < 1.0:
            j = self.input_mix * j + (1.0 - self.input_mix) * self._prev
        img = to_model_images(torch.from_numpy(np.ascontiguousarray(image))[None])
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=self.bf16):
            out, self._state = self.net.step(img, j, self._state)
        pred = out["joints"].float()
        self._prev = pred
        self._info = {k: v[0].float().numpy() for k, v in out.items()}
        return denormalize(pred[0].numpy().astype(np.float64), self.bounds)

    @property
    def info(self) -> dict[str, np.ndarray]:
        return self._info
