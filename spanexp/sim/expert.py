"""The scripted demonstrator that stands in for the paper's joystick teleoperation.

It plans Cartesian waypoints for the tool centre point (TCP) from the true object positions,
moves between them with minimum-jerk timing, and solves IK every control step. Human-like
variation comes from jittered phase durations, grasp offsets and heights; the IK branch is
always the one reached from the home pose, so demos at one position move the same way.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from . import arm
from .ik import IK

GRASP_Z = 0.034  # TCP height at the grasp: pads centred on the lower half of the 62 mm block
PLACE_Z = 0.036


@dataclass(frozen=True)
class ExpertConfig:
    """Variation knobs; zero variation gives the same demo every time."""

    timing_jitter: float = 0.12
    offset_jitter: float = 0.003
    height_jitter: float = 0.015
    close_steps: int = 7


@dataclass
class _Phase:
    steps: int
    pos: np.ndarray  # TCP target at the end of the phase
    grip: float  # gripper command at the end of the phase


def min_jerk(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


class Expert:
    """`reset(block_xy, sheet_xy, rng)` plans one demo; `act(step)` gives the joint targets."""

    def __init__(self, model, episode_steps: int = 100, cfg: ExpertConfig = ExpertConfig()):
        self.ik = IK(model)
        self.episode_steps = episode_steps
        self.cfg = cfg
        self.home_pos, self.tool_rot = self.ik.forward(np.asarray(arm.HOME))
        self._pos: Optional[np.ndarray] = None
        self._grip: Optional[np.ndarray] = None
        self._q = np.asarray(arm.HOME, dtype=np.float64)

    def _phases(self, block_xy: np.ndarray, sheet_xy: Optional[np.ndarray], rng: np.random.Generator,
                grasp_shift: np.ndarray) -> list[_Phase]:
        c = self.cfg
        off = rng.uniform(-c.offset_jitter, c.offset_jitter, size=2)
        hz = rng.uniform(-c.height_jitter, c.height_jitter, size=2)
        grasp = np.array([block_xy[0] + off[0], block_xy[1] + off[1], GRASP_Z]) + grasp_shift
        above = grasp + [0, 0, 0.10 + hz[0]]
        if sheet_xy is None:
            return [
                _Phase(6, self.home_pos, 0.0),
                _Phase(26, above, 0.0),
                _Phase(15, grasp, 0.0),
                _Phase(c.close_steps, grasp, 1.0),
                _Phase(3, grasp, 1.0),
                _Phase(22, grasp + [0, 0, 0.13 + hz[1]], 1.0),
            ]
        # the block hangs in the hand by the grasp shift: centre the block, not the hand, on the sheet
        place = np.array([sheet_xy[0], sheet_xy[1], PLACE_Z]) + grasp_shift
        carry = 0.08 + hz[1]
        return [
            _Phase(3, self.home_pos, 0.0),
            _Phase(17, above, 0.0),
            _Phase(11, grasp, 0.0),
            _Phase(c.close_steps - 1, grasp, 1.0),
            _Phase(2, grasp, 1.0),
            _Phase(10, grasp + [0, 0, carry], 1.0),
            _Phase(17, place + [0, 0, carry], 1.0),
            _Phase(11, place, 1.0),
            _Phase(5, place, 0.0),
            _Phase(8, place + [0, 0, 0.08], 0.0),
        ]

    def reset(self, block_xy: np.ndarray, sheet_xy: Optional[np.ndarray], rng: np.random.Generator,
              grasp_shift: Optional[np.ndarray] = None) -> None:
        """Plan the whole demo: TCP targets and gripper commands for every step. `grasp_shift`
        (m, x y z) moves the grasp point on the block (see sim/perturbation.py)."""
        shift = np.zeros(3) if grasp_shift is None else np.asarray(grasp_shift, dtype=np.float64)
        phases = self._phases(np.asarray(block_xy), None if sheet_xy is None else np.asarray(sheet_xy), rng, shift)
        scale = 1.0 + rng.uniform(-self.cfg.timing_jitter, self.cfg.timing_jitter, size=len(phases))
        steps = np.maximum(1, np.round([p.steps * s for p, s in zip(phases, scale)]).astype(int))
        budget = self.episode_steps - 3
        if steps.sum() > budget:  # keep the whole motion inside the episode
            steps = np.maximum(1, np.floor(steps * budget / steps.sum()).astype(int))
        pos, grip = [], []
        start_pos, start_grip = self.home_pos.copy(), 0.0
        for phase, n in zip(phases, steps):
            s = min_jerk((np.arange(1, n + 1)) / n)[:, None]
            pos.append(start_pos + s * (phase.pos - start_pos))
            grip.append(start_grip + s[:, 0] * (phase.grip - start_grip))
            start_pos, start_grip = phase.pos, phase.grip
        pos, grip = np.concatenate(pos), np.concatenate(grip)
        pad = self.episode_steps + 1 - len(pos)
        self._pos = np.concatenate([pos, np.repeat(pos[-1:], pad, axis=0)])
        self._grip = np.concatenate([grip, np.repeat(grip[-1:], pad)])
        self._q = np.asarray(arm.HOME, dtype=np.float64)

    def near_objects(self, height: float = 0.03) -> np.ndarray:
        """Per step, whether the planned TCP is within `height` of the grasp / place height:
        where the hand works at the block or the sheet and must be precise."""
        if self._pos is None:
            raise RuntimeError("Expert.near_objects called before Expert.reset")
        return self._pos[: self.episode_steps, 2] < min(GRASP_Z, PLACE_Z) + height

    def act(self, step: int) -> np.ndarray:
        """Joint targets (7 arm + gripper command) for the step after `step`."""
        if self._pos is None:
            raise RuntimeError("Expert.act called before Expert.reset")
        k = min(step, len(self._pos) - 1)
        self._q = self.ik.solve(self._pos[k], self.tool_rot, self._q)
        return np.concatenate([self._q, [self._grip[k]]])
