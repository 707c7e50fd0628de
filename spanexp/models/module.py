"""One LightningModule for every net: the paper's loss g = w_i g_i + w_a g_a + alpha g_f
(each term logged), Adam (AdamW with model.weight_decay), the weight averages, the joint bounds kept in the
checkpoint, DSAE's two stages."""
from __future__ import annotations

from contextlib import contextmanager
from typing import Any, Iterator, Optional

import lightning as L
import numpy as np
import torch

from .base import SequenceNet
from .settings import check_settings

# The loss weight of each term a net may return; `points` is the paper's alpha.
TERMS = ("image", "joints", "points", "smooth")


class SequenceModule(L.LightningModule):
    def __init__(self, net: SequenceNet, name: str = "span", alpha: float = 1.0, image_weight: float = 1.0,
                 joint_weight: float = 1.0, lr: float = 1e-3, alpha_warmup_epochs: int = 0,
                 stage1_fraction: float = 0.5, chunk: int = 0, net_config: Optional[dict] = None,
                 image_size: int = 64, channels_last: bool = True, joint_feedback: float = 0.0,
                 initial_state: str = "zero", lr_schedule: str = "constant", ema_decay: float = 0.0,
                 average_from_epoch: int = 0, weight_decay: float = 0.0):
        super().__init__()
        check_settings(alpha=alpha, lr=lr, joint_feedback=joint_feedback, initial_state=initial_state,
                       lr_schedule=lr_schedule, ema_decay=ema_decay, average_from_epoch=average_from_epoch,
                       weight_decay=weight_decay)
        if initial_state == "learned":
            net.recurrent.learn_initial_state()
        self.joint_feedback = joint_feedback
        self.net = net
        self.name = name
        # NHWC convolutions are faster on this CPU; uint8 NHWC frames become NHWC floats for free.
        self.channels_last = channels_last
        if channels_last:
            self.net.to(memory_format=torch.channels_last)
        self.weights = {"image": image_weight, "joints": joint_weight, "points": alpha, "smooth": 1.0}
        self.alpha, self.alpha_warmup_epochs = alpha, alpha_warmup_epochs
        self.lr, self.chunk, self.stage1_fraction = lr, chunk, stage1_fraction
        self.lr_schedule = lr_schedule
        self.weight_decay = float(weight_decay)
        # An exponential moving average of the weights (our choice; the paper is silent): closed-loop success
        # swings between checkpoints 10 epochs apart under a constant Adam rate, and the average of the recent
        # weights is what selection rolls out and what model.ckpt holds. Kept outside the state_dict, so the
        # checkpoint's `net` stays the one set of weights a loader builds.
        self.ema_decay = float(ema_decay)
        # Or a uniform mean of the end-of-epoch weights from epoch average_from_epoch on (stochastic weight
        # averaging's mean, our choice): the untaught positions of a picking draw switch on and off between
        # checkpoints 10 epochs apart, and the mean of those checkpoints holds them between (results/README.md,
        # session 45). Kept in the same slots as the moving average.
        self.average_from_epoch = int(average_from_epoch)
        self._ema: Optional[list[torch.Tensor]] = None
        self._ema_updates = 0
        self._ema_swapped = False
        # Plain containers only: checkpoints load with torch.load(weights_only=True).
        self.save_hyperparameters({"name": name, "alpha": alpha, "image_weight": image_weight,
                                   "joint_weight": joint_weight, "lr": lr, "alpha_warmup_epochs": alpha_warmup_epochs,
                                   "stage1_fraction": stage1_fraction, "chunk": chunk, "joint_feedback": joint_feedback,
                                   "initial_state": initial_state, "lr_schedule": lr_schedule, "ema_decay": ema_decay,
                                   "average_from_epoch": average_from_epoch, "weight_decay": weight_decay,
                                   "net_config": net_config or {}, "image_size": image_size})
        self.register_buffer("joint_bounds", torch.zeros(2, net.joint_dim))
        self.register_buffer("bounds_set", torch.tensor(False))
        self.augmentation = None
        self.spanexp_meta: dict[str, Any] = {}  # resolved config etc., written into every checkpoint

    def on_save_checkpoint(self, checkpoint: dict) -> None:
        checkpoint["spanexp"] = dict(self.spanexp_meta, joint_bounds=self.joint_bounds.tolist())
        if self._ema is not None and not self._ema_swapped:  # a resume needs the average as well as the weights
            checkpoint["spanexp_ema"] = {"updates": self._ema_updates, "weights": [t.clone() for t in self._ema]}

    def on_load_checkpoint(self, checkpoint: dict) -> None:
        # A resume keeps what the resuming run says of itself (a moved dataset, fields added since)
        # over what the killed segment saved; a module loaded for evaluation has nothing of its own.
        self.spanexp_meta = {**checkpoint.get("spanexp", {}), **self.spanexp_meta}
        ema = checkpoint.get("spanexp_ema")
        if ema is not None and (self.ema_decay > 0 or self.average_from_epoch > 0):
            self._ema = [t.clone() for t in ema["weights"]]
            self._ema_updates = int(ema["updates"])

    # --- weight average ------------------------------------------------------------------------------
    def on_train_batch_end(self, outputs, batch, batch_idx) -> None:
        if self.ema_decay > 0:
            # Short memory early on (as timm's and diffusion_policy's EMA warm up), ema_decay once past ~200 steps.
            decay = min(self.ema_decay, (1.0 + self._ema_updates) / (10.0 + self._ema_updates))
            self._fold_in(1.0 - decay)
        # The mean takes each epoch's weights at its last batch, not in on_train_epoch_end: Lightning calls the
        # callbacks' epoch-end hooks (selection, last.ckpt) before the module's, and they must see this epoch.
        elif (self.average_from_epoch > 0 and batch_idx + 1 == self.trainer.num_training_batches
              and self.current_epoch + 1 >= self.average_from_epoch):
            self._fold_in(1.0 / (self._ema_updates + 1))

    def _fold_in(self, weight: float) -> None:
        """Move the average `weight` of the way to the net's weights (the first call copies them)."""
        params = [p.detach() for p in self.net.parameters()]
        if self._ema is None:
            self._ema = [p.clone() for p in params]
        else:
            with torch.no_grad():
                for avg, p in zip(self._ema, params):
                    avg.lerp_(p, weight)
        self._ema_updates += 1

    @property
    def has_average(self) -> bool:
        return self._ema is not None

    def selectable(self, epoch: int) -> bool:
        """Whether selection may keep this epoch's net: with average_from_epoch, only the mean's."""
        return epoch >= self.average_from_epoch

    @contextmanager
    def averaged(self) -> Iterator[None]:
        """Run the block with the averaged weights in the net (a no-op without an average)."""
        if self._ema is None or self._ema_swapped:
            yield
            return
        self._swap()
        try:
            yield
        finally:
            self._swap()

    def _swap(self) -> None:
        with torch.no_grad():
            for avg, p in zip(self._ema, self.net.parameters()):
                held = p.detach().clone()
                p.copy_(avg)
                avg.copy_(held)
        self._ema_swapped = not self._ema_swapped

    def on_validation_epoch_start(self) -> None:
        if self._ema is not None and not self._ema_swapped:
            self._swap()

    def on_validation_epoch_end(self) -> None:
        if self._ema_swapped:
            self._swap()

    # --- data hooks ------------------------------------------------------------------------------
    def set_bounds(self, bounds: np.ndarray) -> None:
        self.joint_bounds.copy_(torch.as_tensor(bounds))
        self.bounds_set.fill_(True)

    def setup(self, stage: str) -> None:
        dm = getattr(self.trainer, "datamodule", None) if self._trainer is not None else None
        if dm is not None and getattr(dm, "bounds", None) is not None:
            self.set_bounds(dm.bounds)
            self.augmentation = dm.augmentation

    # --- loss --------------------------------------------------------------------------------------
    def alpha_now(self) -> float:
        if self.alpha_warmup_epochs <= 0:
            return self.alpha
        return self.alpha * min(1.0, (self.current_epoch + 1) / self.alpha_warmup_epochs)

    def compute_loss(self, images: torch.Tensor, joints: torch.Tensor, noisy: Optional[tuple] = None):
        inputs = noisy if noisy is not None else (images, joints)
        feedback = self.joint_feedback if self.training else 0.0
        noise = self.augmentation.point_noise if self.training and self.augmentation is not None else 0.0
        out = self.net(*inputs, chunk=self.chunk, feedback=feedback, feature_noise=noise)
        terms = self.net.loss_terms(out, images, joints)
        weights = dict(self.weights, points=self.alpha_now())
        total = sum(weights[k] * v for k, v in terms.items())
        return total, terms, out

    def _batch(self, batch):
        from ..data.normalization import to_model_images

        images_u8, joints = batch[0], batch[1]
        return to_model_images(images_u8), joints

    def training_loss(self, batch):
        """A batch of demos with ghosts (sim/ghosts.py) carries the frames the net reads third,
        in several views; the loss always compares with the clean frames."""
        from ..data.normalization import to_model_images

        images, joints = self._batch(batch)
        inputs = images
        if len(batch) > 2:  # [B, views, T, H, W, 3]: one view per sequence, drawn afresh each batch
            views = batch[2]
            pick = torch.randint(0, views.shape[1], (views.shape[0],), device=views.device)
            inputs = to_model_images(views[torch.arange(views.shape[0], device=views.device), pick])
        if self.augmentation is not None and any(self.augmentation.shift):
            images, inputs = self._shifted(images, inputs, self.augmentation.shift)
        noisy = self.augmentation.apply(inputs, joints) if self.augmentation is not None else (inputs, joints)
        loss, terms, _ = self.compute_loss(images, joints, noisy)
        return loss, terms, images.shape[0]

    @staticmethod
    def _shifted(images: torch.Tensor, inputs: torch.Tensor, n: tuple[int, int]) -> tuple[torch.Tensor, torch.Tensor]:
        """augmentation.shift: the frames read and the frames compared with, moved alike."""
        from ..data.augmentation import shift_frames

        if inputs is images:
            (images,) = shift_frames([images], n)
            return images, images
        images, inputs = shift_frames([images, inputs], n)
        return images, inputs

    def training_step(self, batch, batch_idx):
        loss, terms, n = self.training_loss(batch)
        if not torch.isfinite(loss):
            raise FloatingPointError(
                f"non-finite training loss ({loss.item()}) at epoch {self.current_epoch}, batch {batch_idx}: "
                "lower model.lr or check the dataset; the last good checkpoint is kept")
        self.log("train/loss", loss, prog_bar=True, on_epoch=True, on_step=False, batch_size=n)
        for k, v in terms.items():
            self.log(f"train/{k}", v, on_epoch=True, on_step=False, batch_size=n)
        return loss

    def validation_step(self, batch, batch_idx):
        images, joints = self._batch(batch)
        loss, terms, _ = self.compute_loss(images, joints)
        self.log("val/loss", loss, prog_bar=True, batch_size=images.shape[0])
        for k, v in terms.items():
            self.log(f"val/{k}", v, batch_size=images.shape[0])

    # --- DSAE stages ---------------------------------------------------------------------------------
    def on_train_epoch_start(self) -> None:
        if hasattr(self.net, "set_stage") and getattr(self.net, "two_stage", False):
            max_epochs = max(1, self.trainer.max_epochs or 1)
            switch = max(1, int(round(self.stage1_fraction * max_epochs)))
            stage = 1 if self.current_epoch < switch and max_epochs > 1 else 2
            if stage != self.net.stage:
                self.net.set_stage(stage)

    def _optimizer(self) -> torch.optim.Optimizer:
        if self.weight_decay <= 0:
            return torch.optim.Adam(self.parameters(), lr=self.lr)
        # AdamW's decay on the conv and linear weights only (not biases, the softmax temperature or the LSTM's
        # initial state): a limit on how sharply the net can map a point's position to a motion (our choice).
        decay = [p for p in self.parameters() if p.dim() >= 2]
        rest = [p for p in self.parameters() if p.dim() < 2]
        return torch.optim.AdamW([{"params": decay, "weight_decay": self.weight_decay},
                                  {"params": rest, "weight_decay": 0.0}], lr=self.lr)

    def configure_optimizers(self):
        optimizer = self._optimizer()
        if self.lr_schedule == "constant":
            return optimizer
        epochs = max(1, int(self.trainer.max_epochs or 1))
        schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, T_max=epochs, eta_min=0.01 * self.lr)
        return {"optimizer": optimizer, "lr_scheduler": {"scheduler": schedule, "interval": "epoch"}}
