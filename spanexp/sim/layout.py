"""Where things stand on the table: the paper's positions A..E and the object sizes.

Positions are lateral offsets (metres, along world y) from the centre position C.
The paper puts A..E 9 cm apart and teaches A, C and E.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence, Union

LABELS: tuple[str, ...] = ("A", "B", "C", "D", "E")
SPACING = 0.09
TAUGHT: tuple[str, ...] = ("A", "C", "E")

# Table top is at z = 0, the arm base at the origin, the camera looks back at the arm from +x.
BLOCK_ROW_X = 0.50
SHEET_ROW_X = 0.64
# Yellow block 32 x 95 x 62 mm: the 95 mm side along the A..E line so that it shows ~8 px wide
# at 64x64; the gripper closes across its 32 mm side (along x).
BLOCK_HALF = (0.016, 0.0475, 0.031)
# Blue place sheet 70 x 100 mm (70 mm along the line, so neighbours never overlap at 90 mm).
SHEET_HALF = (0.05, 0.035, 0.001)
# Success thresholds (tasks.py), shared with the analysis of how a trial ended (eval/outcome.py):
LIFT_M = 0.03  # picking: the block's bottom this far above the table
RESTING_M = 0.01  # pick-and-place: the block's bottom below this counts as set down


def on_sheet(block_xy, sheet_xy) -> bool:
    """The block's centre lies inside the sheet's outline."""
    dx, dy = abs(float(block_xy[0]) - float(sheet_xy[0])), abs(float(block_xy[1]) - float(sheet_xy[1]))
    return dx < SHEET_HALF[0] and dy < SHEET_HALF[1]
# Lateral reach that the arm, the camera view and the table all cover.
MAX_OFFSET = 0.30

Position = Union[str, float, int]


@dataclass(frozen=True)
class Slot:
    """One resolved position: its label (or a formatted offset) and lateral offset in metres."""

    label: str
    offset: float

    @property
    def taught(self) -> bool:
        return self.label in TAUGHT


def offset_of(label: str) -> float:
    """Lateral offset of a label; A is at -18 cm (left in the camera image), E at +18 cm."""
    return (LABELS.index(label) - 2) * SPACING


def resolve(position: Position) -> Slot:
    """Turn a label ('A'..'E') or an offset in metres into a Slot, or fail naming the value."""
    if isinstance(position, str):
        key = position.strip().upper()
        if key in LABELS:
            return Slot(key, offset_of(key))
        try:
            position = float(key)
        except ValueError:
            raise ValueError(
                f"unknown position {position!r}: use one of the labels {', '.join(LABELS)} "
                f"or a lateral offset in metres from C within +-{MAX_OFFSET}"
            ) from None
    if isinstance(position, bool) or not isinstance(position, (int, float)):
        raise ValueError(f"unknown position {position!r}: use a label A..E or an offset in metres")
    value = float(position)
    if abs(value) > MAX_OFFSET + 1e-9:
        raise ValueError(
            f"position offset {value:+.3f} m is off the workspace: offsets must lie within "
            f"+-{MAX_OFFSET} m of C (labels A..E are {', '.join(f'{offset_of(l):+.2f}' for l in LABELS)})"
        )
    for label in LABELS:
        if abs(offset_of(label) - value) < 1e-9:
            return Slot(label, value)
    return Slot(f"{value:+.3f}", value)


def resolve_all(positions: Iterable[Position]) -> list[Slot]:
    """Resolve a list of positions; an empty list is an error, not a silent no-op."""
    slots = [resolve(p) for p in positions]
    if not slots:
        raise ValueError("the position list is empty: give at least one of A..E or an offset")
    return slots


def taught_slots(labels: Sequence[str] = TAUGHT) -> list[Slot]:
    return [resolve(label) for label in labels]
