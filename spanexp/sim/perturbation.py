"""Wobble on the demonstrator's commands, so that demos show the arm off its path and coming back.

A scripted expert tracks its plan exactly, so every recorded state lies on one of a few clean
paths; a learnt policy drifts a few centimetres off them in closed loop and from there it has
never seen what to do. A human teleoperator's demos are not that clean: the hand wanders and is
brought back. This adds that wander as an Ornstein-Uhlenbeck offset on the commanded arm
joints (the gripper is left alone). The offset decays with time constant `tau` steps, so the
recorded next state after a deviation is part of the way back to the plan: that is what the
net learns to do from its own drifted states (noise injection into demonstrations, as in DART).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

ARM_JOINTS = 7


@dataclass(frozen=True)
class PerturbationConfig:
    """`std`: stationary standard deviation of each arm joint's offset (rad); `tau`: its
    correlation time (control steps); `calm_steps`: steps at the start and end of each grasp or
    release during which the offset is faded out, so the demo still grasps and places."""

    std: float = 0.0
    tau: float = 8.0
    calm_steps: int = 6

    def __post_init__(self) -> None:
        if self.std < 0 or self.tau < 1 or self.calm_steps < 0:
            raise ValueError(
                f"task.demos.perturbation: std={self.std} must be >= 0 (rad), tau={self.tau} >= 1 (steps) "
                f"and calm_steps={self.calm_steps} >= 0")


class JointWobble:
    """Draws one episode's offsets; `apply(step, action, calm)` perturbs one joint command."""

    def __init__(self, cfg: PerturbationConfig, rng: np.random.Generator):
        self.cfg = cfg
        self.rng = rng
        self._decay = 1.0 - 1.0 / cfg.tau
        self._kick = cfg.std * np.sqrt(1.0 - self._decay**2)
        self._offset = rng.normal(0.0, cfg.std, ARM_JOINTS)

    def apply(self, action: np.ndarray, calm: float) -> np.ndarray:
        """`calm` in [0, 1] scales the offset down (1 = no wobble, while the hand is at the block
        or the sheet)."""
        self._offset = self._decay * self._offset + self.rng.normal(0.0, self._kick, ARM_JOINTS)
        out = np.array(action, dtype=np.float64, copy=True)
        out[:ARM_JOINTS] += (1.0 - calm) * self._offset
        return out


def calm_profile(near: np.ndarray, calm_steps: int) -> np.ndarray:
    """Per step, how much to calm the wobble: 1 while the hand is near the block or the sheet
    (`near`), ramping to 0 over `calm_steps` steps around those stretches."""
    calm = near.astype(np.float64)
    if calm_steps <= 0 or not calm.any():
        return calm
    idx = np.flatnonzero(near)
    dist = np.abs(np.arange(len(near))[:, None] - idx[None]).min(axis=1)
    return np.clip(1.0 - dist / float(calm_steps), 0.0, 1.0)
