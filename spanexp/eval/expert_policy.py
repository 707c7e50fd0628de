"""The scripted expert behind the Policy interface: an upper bound for evaluation. It is the
one policy that reads privileged simulator facts (the true block and sheet positions)."""
from __future__ import annotations

from typing import Any, Optional

import numpy as np

from ..sim.expert import Expert


class ExpertPolicy:
    name = "expert"

    def __init__(self, model, episode_steps: int):
        self.expert = Expert(model, episode_steps)
        self._step = 0

    def reset(self, context: Optional[dict[str, Any]] = None) -> None:
        if not context or "block_xy" not in context:
            raise ValueError("the expert policy needs the true block position in its reset context")
        self.expert.reset(context["block_xy"], context.get("sheet_xy"), np.random.default_rng(context.get("seed", 0)),
                          grasp_shift=context.get("grasp_shift"))
        self._step = 0

    def act(self, image: np.ndarray, joints: np.ndarray) -> np.ndarray:
        action = self.expert.act(self._step)
        self._step += 1
        return action

    @property
    def info(self) -> dict[str, np.ndarray]:
        return {}
