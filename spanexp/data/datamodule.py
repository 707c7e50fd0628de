"""A LightningDataModule over a dataset directory (ours or one imported from EIPL's layout).

Split by episode; joint bounds fitted on the training episodes only, kept by the model in
its checkpoint so that a policy in the loop de-normalises with the same numbers.
"""
from __future__ import annotations

from typing import Optional

import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader, Dataset, TensorDataset

from . import dataset as ds
from .augmentation import Augmentation
from .normalization import denormalize, fit_bounds, normalize, to_model_images  # noqa: F401 (re-exported)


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
                             f"{self.expect_joint_dim} (task.joint_dim): use a dataset of this task, or, for your own "
                             f"robot's episodes, set task.joint_dim={data.joint_dim}")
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

