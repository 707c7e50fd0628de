"""Situations of the paper (Fig. 4): default, darker lighting, changed background, obstacles.

A situation is only parameters, applied to an already compiled model at reset, so a user can
set new values from the command line (`situation.light_scale=0.3`) and nothing recompiles.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

SHAPES = ("box", "cylinder", "sphere")
# How many distractors of each shape the scene can hold; more fail at validation.
MAX_DISTRACTORS = {"box": 4, "cylinder": 2, "sphere": 2}
DEFAULT_TABLE_RGBA = (0.62, 0.52, 0.40, 1.0)


@dataclass(frozen=True)
class Distractor:
    """An obstacle: a shape, its colour, where it stands (x, y) and its half-sizes (MuJoCo's)."""

    shape: str
    rgba: tuple[float, float, float, float]
    pos: tuple[float, float]
    size: tuple[float, ...]

    def half_height(self) -> float:
        if self.shape == "box":
            return self.size[2]
        if self.shape == "cylinder":
            return self.size[1]
        return self.size[0]

    def footprint_radius(self) -> float:
        """Radius of a circle covering the object's footprint, used for overlap checks."""
        if self.shape == "box":
            return (self.size[0] ** 2 + self.size[1] ** 2) ** 0.5
        return self.size[0]


@dataclass(frozen=True)
class Situation:
    name: str = "default"
    light_scale: float = 1.0
    table_rgba: tuple[float, float, float, float] = DEFAULT_TABLE_RGBA
    distractors: tuple[Distractor, ...] = field(default_factory=tuple)


_SIZE_LEN = {"box": 3, "cylinder": 2, "sphere": 1}


def parse_rgba(value: Any, where: str) -> tuple[float, float, float, float]:
    try:
        rgba = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{where}={value!r} is not a colour: give [r, g, b, a] in 0..1") from None
    if len(rgba) == 3:
        rgba = rgba + (1.0,)
    if len(rgba) != 4 or not all(0.0 <= v <= 1.0 for v in rgba):
        raise ValueError(f"{where}={list(value)!r} is not a colour: give [r, g, b, a] in 0..1")
    return rgba  # type: ignore[return-value]


def _distractor(spec: Mapping[str, Any], i: int) -> Distractor:
    where = f"situation.distractors[{i}]"
    shape = str(spec.get("shape", ""))
    if shape not in SHAPES:
        raise ValueError(f"{where}.shape={shape!r} is unknown: use one of {', '.join(SHAPES)}")
    pos = tuple(float(v) for v in spec.get("pos", ()))
    if len(pos) != 2:
        raise ValueError(f"{where}.pos={spec.get('pos')!r}: give the table position as [x, y] in metres")
    size = tuple(float(v) for v in spec.get("size", ()))
    if len(size) != _SIZE_LEN[shape] or not all(0.005 <= s <= 0.1 for s in size):
        raise ValueError(
            f"{where}.size={list(size)!r}: a {shape} takes {_SIZE_LEN[shape]} half-size(s) "
            "between 0.005 and 0.1 m (MuJoCo's convention)"
        )
    return Distractor(shape, parse_rgba(spec.get("rgba", (1, 0, 0, 1)), f"{where}.rgba"), pos, size)  # type: ignore[arg-type]


def make_situation(cfg: Mapping[str, Any]) -> Situation:
    """Build a validated Situation from a config mapping (Hydra's `situation` group)."""
    name = str(cfg.get("name", "custom"))
    light = cfg.get("light_scale", 1.0)
    try:
        light = float(light)
    except (TypeError, ValueError):
        raise ValueError(f"situation.light_scale={light!r} is not a number: give a value in [0, 2]") from None
    if not 0.0 <= light <= 2.0:
        raise ValueError(f"situation.light_scale={light} is out of range: give a value in [0, 2] (1 = default)")
    table = parse_rgba(cfg.get("table_rgba", DEFAULT_TABLE_RGBA), "situation.table_rgba")
    specs: Sequence[Mapping[str, Any]] = cfg.get("distractors", None) or ()
    distractors = tuple(_distractor(s, i) for i, s in enumerate(specs))
    for shape, cap in MAX_DISTRACTORS.items():
        count = sum(d.shape == shape for d in distractors)
        if count > cap:
            raise ValueError(f"situation.distractors has {count} of shape {shape!r}; the scene holds at most {cap}")
    return Situation(name, light, table, distractors)
