"""Ghosts: objects rendered into a demo's input frames only, never into its targets.

A net trained on one clean scene reads a block-coloured object it has never seen as the block:
a yellow cylinder or sphere pulls its block points (results/README.md, sessions 31 and 34), at
places that differ from one training to the next. Flat squares pasted into the images did not
teach it otherwise (session 31). Ghosts are real scene objects, lit, shaded and occluded by the
arm like the block, drawn afresh for every demo: a share in the block's colour (half by
default), the rest in any colour, in the three shapes, anywhere on the visible table away from
the block and the sheet. They have no contact (the demonstrator's arm passes through them
unaware), and they sit in a MuJoCo geom group that the camera leaves out by default, so each step
is rendered twice: with them (the input the net reads) and without (the frame it must predict).
Evaluation never shows them.

A ghost may look like the block itself (a block-coloured box of about its size), which no net can
tell from the block, while the target is only ever a block at a taught position; session 53's ghost
trainings lost the untaught B at development seeds 2 and 3 with a point on the block. With
`like_block` off, a block-coloured ghost is a cylinder or a sphere and a box's colour is drawn away
from the block's, as the paper's obstacles are (blocks in other colours, other shapes in its colour).
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from .situation import Distractor, MAX_DISTRACTORS

GROUP = 3  # MuJoCo geom group, hidden by default (mjv_defaultOption shows groups 0-2)
MAX_GHOSTS = dict(MAX_DISTRACTORS)  # a pool of the same size as the situations' obstacles
BLOCK_RGB = (0.95, 0.80, 0.05)  # the block's rgba in the scene (scene.py)
COLOUR_JITTER = 0.1
UNLIKE_BLOCK_RGB = 0.35  # with like_block off: the least RGB distance of a not-block-coloured ghost from the block
BLOCK_SHARE = 0.5  # the chance a ghost is block-coloured, unless asked otherwise
HALF_SIZE = (0.012, 0.03)  # m, every half-size of a ghost (the block's: 16 x 47.5 x 31 mm)
AREA_X = (0.28, 0.74)  # m, the table from just in front of the arm base to the camera's near edge
AREA_Y = 0.30  # m, |y|: the table's width in view
CLEARANCE = 0.03  # m, between a ghost's footprint and the block, the sheet or another ghost
_SIZE_LEN = {"box": 3, "cylinder": 2, "sphere": 1}
_TRIES = 200


def draw_ghosts(rng: np.random.Generator, n: int, keep_clear: list[tuple[float, float, float, float]],
                block_share: float = BLOCK_SHARE, like_block: bool = True) -> tuple[Distractor, ...]:
    """U{0..n} ghosts of random shape, size, colour and place. `keep_clear` holds rectangles
    (x, y, half-x, half-y) that no ghost may come within CLEARANCE of (the block, the sheet). Each
    ghost is block-coloured with probability `block_share`: at 1, none can pass for the blue sheet.
    With `like_block` false no ghost is a block-coloured box (see the module's docstring)."""
    count = int(rng.integers(0, n + 1))
    left = dict(MAX_GHOSTS)
    placed: list[Distractor] = []
    for _ in range(count):
        if like_block:  # this order of draws, so that the ghosts of earlier datasets stay as they were
            shape = str(rng.choice([s for s, k in left.items() if k > 0]))
            size = tuple(float(v) for v in rng.uniform(*HALF_SIZE, _SIZE_LEN[shape]))
            rgba = _colour(rng, block_share)
        else:
            shape, rgba = _unlike_block(rng, left, block_share)
            size = tuple(float(v) for v in rng.uniform(*HALF_SIZE, _SIZE_LEN[shape]))
        left[shape] -= 1
        ghost = Distractor(shape, rgba, (0.0, 0.0), size)
        pos = _place(rng, ghost.footprint_radius(), keep_clear, placed)
        if pos is not None:
            placed.append(Distractor(shape, ghost.rgba, pos, size))
    return tuple(placed)


def _colour(rng: np.random.Generator, block_share: float) -> tuple[float, float, float, float]:
    if rng.random() < block_share:
        rgb = np.clip(np.asarray(BLOCK_RGB) + rng.uniform(-COLOUR_JITTER, COLOUR_JITTER, 3), 0.0, 1.0)
    else:
        rgb = rng.uniform(0.0, 1.0, 3)
    return (float(rgb[0]), float(rgb[1]), float(rgb[2]), 1.0)


def _unlike_block(rng: np.random.Generator, left: dict[str, int],
                  block_share: float) -> tuple[str, tuple[float, float, float, float]]:
    """A shape and colour that together never make a block: block-coloured ghosts are cylinders or
    spheres (while any are left, else the ghost takes another colour), other colours keep away
    from the block's."""
    block_coloured = rng.random() < block_share
    shapes = [s for s, k in left.items() if k > 0 and not (block_coloured and s == "box")]
    if not shapes:
        block_coloured, shapes = False, [s for s, k in left.items() if k > 0]
    shape = str(rng.choice(shapes))
    if block_coloured:
        return shape, _colour(rng, 1.0)
    while True:
        rgb = rng.uniform(0.0, 1.0, 3)
        if np.linalg.norm(rgb - np.asarray(BLOCK_RGB)) >= UNLIKE_BLOCK_RGB:
            return shape, (float(rgb[0]), float(rgb[1]), float(rgb[2]), 1.0)


def _place(rng: np.random.Generator, radius: float, keep_clear: list[tuple[float, float, float, float]],
           placed: list[Distractor]) -> Optional[tuple[float, float]]:
    """A free spot by rejection; None when the table is too crowded (the ghost is dropped)."""
    for _ in range(_TRIES):
        x, y = rng.uniform(*AREA_X), rng.uniform(-AREA_Y, AREA_Y)
        near_rect = any(abs(x - cx) < hx + radius + CLEARANCE and abs(y - cy) < hy + radius + CLEARANCE
                        for cx, cy, hx, hy in keep_clear)
        near_ghost = any(np.hypot(x - g.pos[0], y - g.pos[1]) < radius + g.footprint_radius() + CLEARANCE
                         for g in placed)
        if not (near_rect or near_ghost):
            return (float(x), float(y))
    return None
