"""How a trial ended, from the block's path: where a policy fails, not only whether.

A success rate says nothing of *why* pick-and-place fails; the block's trajectory does: it was
never lifted (approach or grasp), still carried when the episode ended (too slow), set down off
the sheet (transport or place: `sheet_dxy_m` says which way), or it ended on the sheet but the
task's end state was not met (still held, not at rest, gripper not opened). The lift threshold is
the picking task's success height; `lift_step`, the first step above it, compares a policy's
timing with the expert's. `grip_dxy_m`, where on the block the hand held it at that step, tells a
block gripped at its end (and so set down that far off the sheet) from one carried to the wrong place.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from ..sim import layout

OUTCOMES = ("success", "not_lifted", "dropped", "carried_at_end", "off_sheet", "on_sheet_not_released")


def classify(block_pos: np.ndarray, success: bool, sheet_xy: Optional[np.ndarray] = None,
             hand_pos: Optional[np.ndarray] = None) -> dict:
    """block_pos [T, 3] (world, m) -> {outcome, max_lift_m, lift_step[, sheet_offset_m, sheet_dxy_m, grip_dxy_m]}.

    With hand_pos [T, 3] (the gripper's centre) and a lift, grip_dxy_m is the hand's xy minus the
    block's at the lift step: a block held off its centre by d lands about -d from where the hand
    lets go.

    Picking: success | not_lifted | dropped (lifted, then not held at the end).
    Pick-and-place: success | not_lifted | carried_at_end (off the sheet, still in the air) |
    off_sheet (set down off it) | on_sheet_not_released.
    """
    path = np.asarray(block_pos, dtype=np.float64)
    lift = path[:, 2] - layout.BLOCK_HALF[2]
    above = np.flatnonzero(lift >= layout.LIFT_M)
    out: dict = {"max_lift_m": round(float(lift.max()), 4), "lift_step": int(above[0]) if above.size else None}
    if hand_pos is not None and above.size:
        grip = np.asarray(hand_pos, dtype=np.float64)[above[0], :2] - path[above[0], :2]
        out["grip_dxy_m"] = [round(float(v), 4) for v in grip]
    if sheet_xy is not None:
        dxy = path[-1, :2] - np.asarray(sheet_xy, dtype=np.float64)
        out["sheet_offset_m"] = round(float(np.hypot(*dxy)), 4)
        out["sheet_dxy_m"] = [round(float(v), 4) for v in dxy]
    if success:
        out["outcome"] = "success"
    elif not above.size:
        out["outcome"] = "not_lifted"
    elif sheet_xy is None:
        out["outcome"] = "dropped"
    elif layout.on_sheet(path[-1, :2], sheet_xy):
        out["outcome"] = "on_sheet_not_released"
    else:
        out["outcome"] = "carried_at_end" if lift[-1] >= layout.RESTING_M else "off_sheet"
    return out


def counts(records: list[dict]) -> dict:
    """{outcome: n} over the records that have one (results made before outcomes have none)."""
    found = [r["outcome"] for r in records if "outcome" in r]
    return {name: found.count(name) for name in OUTCOMES if name in found}
