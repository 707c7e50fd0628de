"""Noise and changes on a batch's input frames and joints (targets stay clean, as EIPL trains
SARNN), and the per-sequence frame shift that moves the targets too.

Its own module so that a config's augmentation values can be checked with torch alone, before
Lightning is imported (spanexp.pipeline.specs.validate_model).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Union

import torch


@dataclass(frozen=True)
class Augmentation:
    """Noise on the *inputs* only; targets stay clean (as EIPL trains SARNN)."""

    image_noise: float = 0.0      # std of Gaussian pixel noise, images in [0, 1]
    brightness: float = 0.0       # per-sequence brightness shift, U(-b, b)
    contrast: float = 0.0         # per-sequence contrast scale, U(1 - c, 1 + c)
    joint_noise: float = 0.0      # std of Gaussian noise on normalised joints
    point_noise: float = 0.0      # std of Gaussian noise on the attention points the LSTM reads ([0, 1] units)
    joint_offset: float = 0.0     # std of one Gaussian offset per sequence and joint, on normalised joints
    hue: float = 0.0              # per-sequence hue turn about the grey axis, U(-h, h) of a full turn (0.5 = 180 deg)
    saturation: float = 0.0       # per-sequence saturation scale, U(1 - s, 1 + s)
    patches: int = 0              # per sequence, U{0..n} rectangles of one random colour each, held in place over its frames
    decoys: int = 0               # per sequence, U{0..n} small squares near `decoy_rgb` (the object's colour), held still
    decoy_rgb: tuple[float, float, float] = (0.85, 0.77, 0.05)   # the block as rendered in the default scene
    shift: Union[int, Sequence[int]] = 0   # per sequence, every frame moved by U{-n..n} px in x and in y, or [nx, ny]
                                           # for each axis (x: the image's columns, along the A..E line); targets too

    def __post_init__(self):
        for name in ("image_noise", "brightness", "contrast", "joint_noise", "point_noise", "joint_offset", "hue",
                     "saturation"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"augmentation.{name}={getattr(self, name)} must lie in [0, 1]")
        for name in ("patches", "decoys"):
            n = getattr(self, name)
            if not (isinstance(n, int) and not isinstance(n, bool) and 0 <= n <= MAX_PATCHES):
                raise ValueError(f"augmentation.{name}={n!r}: give a whole number of {name} in [0, {MAX_PATCHES}]")
        object.__setattr__(self, "shift", shift_pair(self.shift))
        rgb = tuple(self.decoy_rgb)
        if len(rgb) != 3 or not all(isinstance(v, (int, float)) and 0.0 <= v <= 1.0 for v in rgb):
            raise ValueError(f"augmentation.decoy_rgb={list(rgb)!r}: give [r, g, b] in 0..1 (the object's colour)")
        object.__setattr__(self, "decoy_rgb", tuple(float(v) for v in rgb))

    def active(self) -> bool:
        return any((self.image_noise, self.brightness, self.contrast, self.joint_noise, self.joint_offset, self.hue,
                    self.saturation, self.patches, self.decoys))

    def apply(self, images: torch.Tensor, joints: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """images [B, T, 3, H, W] float, joints [B, T, D]; returns noisy copies."""
        if not self.active():
            return images, joints
        b = images.shape[0]
        shape = (b, 1, 1, 1, 1)
        if self.patches:  # objects in the scene first: the light and the camera noise fall on them too
            images = paste_patches(images, self.patches)
        if self.decoys:
            images = paste_patches(images, self.decoys, rgb=self.decoy_rgb, sides=DECOY_SIDE, square=True)
        if self.hue or self.saturation:
            images = torch.einsum("bij,btjhw->btihw", colour_matrices(b, self.hue, self.saturation, images.device), images)
        if self.contrast:
            mean = images.mean(dim=(1, 2, 3, 4), keepdim=True)
            scale = 1 + (torch.rand(shape, device=images.device) * 2 - 1) * self.contrast
            images = (images - mean) * scale + mean
        if self.brightness:
            images = images + (torch.rand(shape, device=images.device) * 2 - 1) * self.brightness
        if self.image_noise:
            images = images + torch.randn_like(images) * self.image_noise
        if self.joint_noise:
            joints = joints + torch.randn_like(joints) * self.joint_noise
        if self.joint_offset:
            # i.i.d. noise averages out over the steps an LSTM integrates; an offset held for
            # the whole sequence does not, so only the image can tell where the arm really is
            joints = joints + torch.randn(b, 1, joints.shape[-1], device=joints.device) * self.joint_offset
        return images.clamp(0, 1), joints


MAX_PATCHES = 8
MAX_SHIFT = 16                # px, augmentation.shift per axis: a quarter of a 64 px frame
PATCH_SIDE = (0.05, 0.125)  # a patch's side as a fraction of the frame's: 3-8 px of 64, about a block's size
DECOY_SIDE = (0.05, 0.08)   # 3-5 px of 64: squares, not the block's 6 x 9 px footprint
DECOY_JITTER = 0.1          # each decoy's colour: decoy_rgb + U(-j, j) per channel


def shift_pair(shift) -> tuple[int, int]:
    """augmentation.shift as (nx, ny) px: n is (n, n); [nx, ny] gives each axis its own."""
    pair = list(shift) if isinstance(shift, (list, tuple)) else [shift, shift]
    if len(pair) != 2 or not all(isinstance(v, int) and not isinstance(v, bool) and 0 <= v <= MAX_SHIFT for v in pair):
        raise ValueError(f"augmentation.shift={shift!r}: give a whole number of pixels in [0, {MAX_SHIFT}] (0 = off), "
                         "or [x, y] for each axis, e.g. [4, 0] to move the frames along their rows only")
    return pair[0], pair[1]


def shift_frames(frames: Sequence[torch.Tensor], n) -> list[torch.Tensor]:
    """Move every frame of each sequence by one offset U{-nx..nx} px in x (columns) and U{-ny..ny} in
    y (rows), n = nx = ny or (nx, ny), drawn per sequence and shared by all of `frames` (each
    [B, T, C, H, W]: the frames the net reads and the frames its image loss compares with); the edge
    pixels fill what moves in (as DrQ's padded crop).

    Why: with the camera fixed, a net may tell the taught motions apart by where the block sits in
    the frame alone; moved frames keep only where the block sits against the hand and the table,
    which is what an untaught position changes (our choice; the paper names no augmentation).
    Unlike the input noise, this moves the targets too: a net asked to predict an unmoved frame
    from a moved one would have to learn the absolute position after all.
    """
    nx, ny = shift_pair(n)
    if not (nx or ny):
        return list(frames)
    b, _, _, h, w = frames[0].shape
    device = frames[0].device
    dy, dx = (torch.randint(-m, m + 1, (b,), device=device) for m in (ny, nx))  # both drawn: one stream for any n
    rows = (torch.arange(h, device=device) - dy[:, None]).clamp(0, h - 1)  # [B, H]: the source row of each row
    cols = (torch.arange(w, device=device) - dx[:, None]).clamp(0, w - 1)
    out = []
    for f in frames:
        idx_r = rows[:, None, None, :, None].expand(-1, f.shape[1], f.shape[2], -1, w)
        moved = f.gather(3, idx_r)
        idx_c = cols[:, None, None, None, :].expand(-1, f.shape[1], f.shape[2], h, -1)
        out.append(moved.gather(4, idx_c))
    return out


def paste_patches(images: torch.Tensor, n: int, rgb: Optional[tuple[float, float, float]] = None,
                  sides: tuple[float, float] = PATCH_SIDE, square: bool = False) -> torch.Tensor:
    """Paste U{0..n} rectangles of one colour each into every frame of each sequence of
    `images` [B, T, 3, H, W], at the same place in all its frames, as objects standing still.
    The colour is random, or `rgb` jittered by DECOY_JITTER; `square` makes both sides equal.

    Why: a net trained on one scene may read a block-like or block-coloured object the demos
    never had as the block (with obstacles, points jump to the green box, results/README.md
    session 21; at training seed 0 of the sheet-spread recipe, to the yellow cylinder, session 31).
    Targets stay clean, so the image loss teaches the net to see past them.
    """
    b, _, _, h, w = images.shape
    device = images.device
    counts = torch.randint(0, n + 1, (b,), device=device)
    rows, cols = torch.arange(h, device=device), torch.arange(w, device=device)
    for i in range(n):
        ph = _sides(b, h, device, sides)
        pw = ph if square else _sides(b, w, device, sides)
        top = (torch.rand(b, device=device) * (h - ph + 1)).long()
        left = (torch.rand(b, device=device) * (w - pw + 1)).long()
        inside_r = (rows >= top[:, None]) & (rows < (top + ph)[:, None])
        inside_c = (cols >= left[:, None]) & (cols < (left + pw)[:, None])
        mask = inside_r[:, :, None] & inside_c[:, None, :] & (counts > i)[:, None, None]  # [B, H, W]
        if rgb is None:
            colour = torch.rand(b, 3, device=device, dtype=images.dtype)
        else:
            jitter = (torch.rand(b, 3, device=device, dtype=images.dtype) * 2 - 1) * DECOY_JITTER
            colour = (torch.tensor(rgb, device=device, dtype=images.dtype) + jitter).clamp(0, 1)
        images = torch.where(mask[:, None, None], colour[:, None, :, None, None], images)
    return images


def _sides(b: int, size: int, device, sides: tuple[float, float] = PATCH_SIDE) -> torch.Tensor:
    lo, hi = (max(1, round(f * size)) for f in sides)
    return torch.randint(lo, hi + 1, (b,), device=device)


def colour_matrices(n: int, hue: float, saturation: float, device=None) -> torch.Tensor:
    """[n, 3, 3] RGB maps that turn the hue about the grey axis by U(-hue, hue) of a full turn and
    scale the saturation by U(1 - s, 1 + s); grey pixels stay as they are.

    Why: a block's features are read from 3x3 neighbourhoods that include the table around it, so
    a net that has seen one table colour reads the block elsewhere on another (results/README.md,
    session 11). Turning the hue of the whole frame changes the colour in which block and table
    differ without telling the net what the table is.
    """
    turns = (torch.rand(n, device=device) * 2 - 1) * hue
    return colour_matrix(turns, 1 + (torch.rand(n, device=device) * 2 - 1) * saturation)


def colour_matrix(turns: torch.Tensor, scale: torch.Tensor) -> torch.Tensor:
    """[n, 3, 3]: a hue turn of `turns` [n] (1 = 360 deg, red -> green -> blue) about the grey
    axis, with the colour away from grey scaled by `scale` [n] (0 = grey)."""
    device = turns.device
    grey = torch.full((3, 3), 1 / 3, device=device)
    c = 3 ** -0.5
    cross = torch.tensor([[0.0, -c, c], [c, 0.0, -c], [-c, c, 0.0]], device=device)
    theta = (turns * 2 * torch.pi)[:, None, None]
    chroma = torch.cos(theta) * (torch.eye(3, device=device) - grey) + torch.sin(theta) * cross
    return grey + scale[:, None, None] * chroma
