"""A LightningDataModule over a dataset directory (ours or one imported from EIPL's layout).

Split by episode; joint bounds fitted on the training episodes only, kept by the model in
its checkpoint so that a policy in the loop de-normalises with the same numbers.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Union

import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader, Dataset, TensorDataset

from . import dataset as ds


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


def fit_bounds(joints: np.ndarray, margin: float = 0.05, min_range: float = 1e-3) -> np.ndarray:
    """[2, D] (min, max) over episodes and time, widened by `margin` of the range on each side."""
    lo, hi = joints.min(axis=(0, 1)), joints.max(axis=(0, 1))
    span = np.maximum(hi - lo, min_range)
    return np.stack([lo - margin * span, hi + margin * span]).astype(np.float32)


def normalize(joints, bounds):
    return (joints - bounds[0]) / (bounds[1] - bounds[0])


def denormalize(joints, bounds):
    return joints * (bounds[1] - bounds[0]) + bounds[0]


def split_episodes(n: int, val_episodes: int, seed: int) -> tuple[list[int], list[int]]:
    if not 0 <= val_episodes < n:
        raise ValueError(f"data.val_episodes={val_episodes}: must be in [0, {n - 1}] for a dataset of {n} episodes")
    order = np.random.default_rng(seed).permutation(n)
    return sorted(order[val_episodes:].tolist()), sorted(order[:val_episodes].tolist())


class EpisodeDataModule(L.LightningDataModule):
    """Whole episodes in memory (12 x 100 x 64 x 64 x 3 bytes = 15 MB): uint8 images, joints."""

    def __init__(self, dataset_dir: str, batch_size: int = 4, val_episodes: int = 0, seed: int = 0,
                 num_workers: int = 0, augmentation: Optional[dict] = None, expect_joint_dim: Optional[int] = None,
                 expect_task: Optional[str] = None, bounds: Optional[np.ndarray] = None):
        """`bounds` [2, D] fixes the joint scale (a fine-tuned net keeps its start's); None fits
        it on the training episodes."""
        super().__init__()
        self.dataset_dir = str(dataset_dir)
        if batch_size < 1:
            raise ValueError(f"data.batch_size={batch_size} must be >= 1")
        self.batch_size, self.val_episodes, self.seed, self.num_workers = batch_size, val_episodes, seed, num_workers
        self.augmentation = Augmentation(**(augmentation or {}))
        self.expect_joint_dim, self.expect_task = expect_joint_dim, expect_task
        self.bounds: Optional[np.ndarray] = None if bounds is None else np.asarray(bounds, np.float64)
        self._train: Optional[Dataset] = None
        self._val: Optional[Dataset] = None
        self._shuffle: Optional[torch.Generator] = None
        self._shuffle_state: Optional[torch.Tensor] = None

    def setup(self, stage: Optional[str] = None) -> None:
        if self._train is not None:
            return
        data = ds.open_dataset(self.dataset_dir)
        if self.expect_joint_dim is not None and data.joint_dim != self.expect_joint_dim:
            raise ValueError(f"dataset {data.root} has joint_dim={data.joint_dim}, the model expects "
                             f"{self.expect_joint_dim} (task.joint_dim): use a dataset of this task")
        if self.expect_task and data.task not in (self.expect_task, "imported"):
            raise ValueError(f"dataset {data.root} was recorded for task={data.task}, not {self.expect_task}")
        images, joints, ghosts = data.arrays_with_ghosts()
        train_idx, val_idx = split_episodes(len(data), self.val_episodes, self.seed)
        if self.bounds is None:
            self.bounds = fit_bounds(joints[train_idx])
        elif self.bounds.shape != (2, data.joint_dim):
            raise ValueError(f"joint bounds of shape {self.bounds.shape} for a dataset of {data.joint_dim} joints")
        norm = normalize(joints, self.bounds).astype(np.float32)
        images_t = torch.from_numpy(images)  # uint8 [N, T, H, W, 3]; converted per batch
        joints_t = torch.from_numpy(norm)
        # with ghosts a training batch is (targets, joints, input views): the net reads frames with
        # them and predicts the frames without; validation reads the clean frames as before
        train = (images_t[train_idx], joints_t[train_idx]) + (
            (torch.from_numpy(ghosts)[train_idx],) if ghosts is not None else ())
        self._train = TensorDataset(*train)
        self._val = TensorDataset(images_t[val_idx], joints_t[val_idx]) if val_idx else None
        self.train_indices, self.val_indices = train_idx, val_idx

    def train_dataloader(self) -> DataLoader:
        self._shuffle = torch.Generator().manual_seed(self.seed)
        if self._shuffle_state is not None:  # a resume: draw the orders the killed run would have drawn next
            self._shuffle.set_state(self._shuffle_state)
            self._shuffle_state = None
        return DataLoader(self._train, batch_size=self.batch_size, shuffle=True, generator=self._shuffle,
                          num_workers=self.num_workers, drop_last=False)

    def state_dict(self) -> dict:
        """Kept in every checkpoint: without it a resumed training would shuffle its next epoch
        as its first, and end with other weights than an uninterrupted one."""
        return {"shuffle": self._shuffle.get_state()} if self._shuffle is not None else {}

    def load_state_dict(self, state: dict) -> None:
        self._shuffle_state = state.get("shuffle")

    def val_dataloader(self):
        if self._val is None:
            return []
        return DataLoader(self._val, batch_size=self.batch_size, num_workers=self.num_workers)


def to_model_images(images_uint8: torch.Tensor) -> torch.Tensor:
    """uint8 [..., H, W, 3] -> float [..., 3, H, W] in [0, 1]."""
    return images_uint8.movedim(-1, -3).float().div_(255.0)
