"""The policy side of the control loop: `reset()`, then `act(image, joints) -> next joints`
every 100 ms. It knows nothing of MuJoCo, so a real robot's 10 Hz loop can call it too."""
from __future__ import annotations

from typing import Any, Optional, Protocol

import numpy as np


class Policy(Protocol):
    name: str

    def reset(self, context: Optional[dict[str, Any]] = None) -> None:
        """Start an episode. `context` may carry privileged facts (only the expert uses them)."""

    def act(self, image: np.ndarray, joints: np.ndarray) -> np.ndarray:
        """image uint8 [H, W, 3], measured joints [D] -> next joint targets [D]."""

    @property
    def info(self) -> dict[str, np.ndarray]:
        """What the last `act` saw inside (attention points, LSTM state), for analysis."""


class HoldStill:
    """Sends the measured joints back: the arm never moves (a floor for success rates)."""

    name = "hold"

    def reset(self, context: Optional[dict[str, Any]] = None) -> None:
        pass

    def act(self, image: np.ndarray, joints: np.ndarray) -> np.ndarray:
        return np.asarray(joints, dtype=np.float64).copy()

    @property
    def info(self) -> dict[str, np.ndarray]:
        return {}
