"""Wobble on the demonstrator's commands, so that demos show the arm off its path and coming back.

A scripted expert tracks its plan exactly, so every recorded state lies on one of a few clean
paths; a learnt policy drifts a few centimetres off them in closed loop and from there it has
never seen what to do. A human teleoperator's demos are not that clean: the hand wanders and is
brought back. This adds that wander as an Ornstein-Uhlenbeck offset on the commanded arm
joints (the gripper is left alone). The offset decays with time constant `tau` steps, so the
recorded next state after a deviation is part of the way back to the plan: that is what the
net learns to do from its own drifted states (noise injection into demonstrations, as in DART).

A human also takes the block at a slightly different spot each time, where the scripted
expert grasps within 3 mm of one point: `grasp_offset` shifts each demo's grasp point on the
block (and so how the block hangs in the hand while it is carried). A net's own grasps land
1-2 cm off that point, and from there it had never seen the block carried.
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
    grasp_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)  # half-ranges (m) of a uniform grasp-point shift, x y z

    def __post_init__(self) -> None:
        if self.std < 0 or self.tau < 1 or self.calm_steps < 0:
            raise ValueError(
                f"task.demos.perturbation: std={self.std} must be >= 0 (rad), tau={self.tau} >= 1 (steps) "
                f"and calm_steps={self.calm_steps} >= 0")
        g = tuple(float(v) for v in self.grasp_offset) if isinstance(self.grasp_offset, (list, tuple)) else ()
        if len(g) != 3 or min(g) < 0 or g[0] > 0.01 or g[1] > 0.03 or g[2] > 0.02:
            raise ValueError(
                f"task.demos.perturbation.grasp_offset={self.grasp_offset}: give 3 half-ranges (m) for x y z, "
                "each >= 0 and at most 0.01 / 0.03 / 0.02 (the 32 x 95 x 62 mm block must stay in the hand)")
        object.__setattr__(self, "grasp_offset", g)
        # 8 from YAML and 8.0 from the default or the command line are one wander: one dataset key
        tau = float(self.tau)
        object.__setattr__(self, "tau", int(tau) if tau.is_integer() else tau)
        if float(self.calm_steps) != int(self.calm_steps):
            raise ValueError(f"task.demos.perturbation.calm_steps={self.calm_steps}: give a whole number of steps")
        object.__setattr__(self, "calm_steps", int(self.calm_steps))

    @property
    def active(self) -> bool:
        return self.std > 0 or any(self.grasp_offset)

    def draw_grasp_shift(self, rng: np.random.Generator) -> np.ndarray:
        return rng.uniform(-1.0, 1.0, 3) * np.asarray(self.grasp_offset)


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
