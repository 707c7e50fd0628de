"""How a trial ended, from the block's path: where a policy fails, not only whether.

A success rate says nothing of *why* pick-and-place fails; the block's trajectory does: it was
never lifted (approach or grasp), lifted but set down or dropped off the sheet (transport or
place), or it ended on the sheet but the task's end state was not met (still held, not at rest,
gripper not opened). The grasp threshold is the picking task's success threshold.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from ..sim import layout

LIFT_M = 0.03  # the picking task's success height (sim/tasks.py)
OUTCOMES = ("success", "not_lifted", "dropped", "off_sheet", "on_sheet_not_released")


def classify(block_pos: np.ndarray, success: bool, sheet_xy: Optional[np.ndarray] = None) -> dict:
    """block_pos [T, 3] (world, m) -> {outcome, max_lift_m[, sheet_offset_m]} for one trial.

    Picking: success | not_lifted | dropped (lifted, then not held at the end).
    Pick-and-place: success | not_lifted | off_sheet | on_sheet_not_released.
    """
    lift = np.asarray(block_pos, dtype=np.float64)[:, 2] - layout.BLOCK_HALF[2]
    out = {"max_lift_m": round(float(lift.max()), 4)}
    if sheet_xy is not None:
        dx, dy = np.abs(np.asarray(block_pos, dtype=np.float64)[-1, :2] - np.asarray(sheet_xy, dtype=np.float64))
        out["sheet_offset_m"] = round(float(np.hypot(dx, dy)), 4)
        on_sheet = dx < layout.SHEET_HALF[0] and dy < layout.SHEET_HALF[1]
    if success:
        out["outcome"] = "success"
    elif out["max_lift_m"] < LIFT_M:
        out["outcome"] = "not_lifted"
    elif sheet_xy is None:
        out["outcome"] = "dropped"
    else:
        out["outcome"] = "on_sheet_not_released" if on_sheet else "off_sheet"
    return out


def counts(records: list[dict]) -> dict:
    """{outcome: n} over the records that have one (results made before outcomes have none)."""
    found = [r["outcome"] for r in records if "outcome" in r]
    return {name: found.count(name) for name in OUTCOMES if name in found}
