"""DSAE + LSTM (Finn et al. 2016, paper Table I), two-stage by default.

Stage 1, the deep spatial autoencoder: conv 64 (7x7, stride 2) -> 32 (5x5) -> 16 (5x5),
spatial soft-argmax to 16 points, a linear decoder to the downsampled grayscale frame, and
Finn's smoothness penalty on point velocity. Stage 2: the LSTM on [frozen points, joints]
predicts the next joints. Sizes are Finn's, on our 64x64 frames; the reconstruction target
is 16x16 grayscale (Finn: 60x60 -> 32x32; our choice, in proportion).
"""
from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from .base import Recurrent, SequenceNet, mse
from .conv import conv_stack
from .span import check_k_and_size
from .spatial_softmax import SpatialSoftmax

_GRAY = (0.299, 0.587, 0.114)


def grayscale_small(images: torch.Tensor, size: int) -> torch.Tensor:
    """[..., 3, H, W] -> [..., size*size] grayscale, area-downsampled."""
    lead = images.shape[:-3]
    w = torch.tensor(_GRAY, device=images.device, dtype=images.dtype).view(3, 1, 1)
    gray = (images.flatten(0, -4) * w).sum(dim=-3, keepdim=True)
    small = F.adaptive_avg_pool2d(gray, size)
    return small.reshape(*lead, size * size)


class DSAELSTM(SequenceNet):
    name = "dsae_lstm"

    def __init__(self, joint_dim: int = 8, k: int = 16, hidden: int = 50, image_size: int = 64,
                 recon_size: int = 16, smooth_weight: float = 1.0, temperature: float = 1.0,
                 two_stage: bool = True):
        super().__init__()
        self.joint_dim, self.k, self.recon_size = joint_dim, k, recon_size
        self.smooth_weight, self.two_stage = smooth_weight, two_stage
        size = check_k_and_size(k, image_size, [7, 5, 5], [2, 1, 1], model="dsae_lstm")
        # map cell m sits over conv-1 cell m + 4, whose 7x7 window centres at 2 (m + 4) + 3
        self.point_scale, self.point_offset = 2 * (size - 1), 11.0
        self.encoder = conv_stack([3, 64, 32, k], kernel=[7, 5, 5], stride=[2, 1, 1], last_activation=False)
        self.softmax = SpatialSoftmax(temperature, learnable=True)
        self.decoder = nn.Linear(2 * k, recon_size * recon_size)
        self.recurrent = Recurrent(2 * k + joint_dim, hidden, joint_dim)
        self.stage = 1 if two_stage else 0  # 0 = joint training, 1 = autoencoder, 2 = LSTM

    def set_stage(self, stage: int) -> None:
        """Stage 2 freezes the autoencoder (requires_grad off, so Adam leaves it alone)."""
        self.stage = stage
        for p in [*self.encoder.parameters(), *self.softmax.parameters(), *self.decoder.parameters()]:
            p.requires_grad_(stage != 2)

    def control_encode(self, frames: torch.Tensor) -> dict[str, torch.Tensor]:
        points, _ = self.softmax(self.encoder(frames))
        return {"rnn_in": points.flatten(1), "points": points}

    def encode(self, frames: torch.Tensor) -> dict[str, torch.Tensor]:
        enc = self.control_encode(frames)
        flat = enc["rnn_in"]
        return dict(enc, rnn_in=flat.detach() if self.stage == 2 else flat, recon=self.decoder(flat))

    def heads(self, hidden, enc):
        return {"joints": self.recurrent.joints(hidden)}

    def loss_terms(self, out, images, joints):
        terms = {}
        if self.stage in (0, 1):
            target = grayscale_small(images, self.recon_size)
            pts = out["enc_points"]
            accel = pts[:, 2:] - 2 * pts[:, 1:-1] + pts[:, :-2]
            terms["image"] = mse(out["enc_recon"], target)
            terms["smooth"] = self.smooth_weight * torch.mean(accel.float() ** 2)
        if self.stage in (0, 2):
            terms["joints"] = mse(out["joints"], joints[:, 1:])
        return terms
