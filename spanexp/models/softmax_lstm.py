"""2D Softmax + LSTM (Levine et al. 2016, paper Table I): conv stack -> spatial softmax with a
learned temperature -> feature points -> LSTM with joints -> next joints. No image loss,
so nothing but the joint error shapes the points.

Sizes adapted to 64x64 (our choice; the paper gives none): valid 3x3 convs 3->32->32->k.
"""
from __future__ import annotations

from typing import Sequence

import torch

from .base import Recurrent, SequenceNet, mse
from .span import check_k_and_size
from .conv import conv_stack
from .spatial_softmax import SpatialSoftmax


class SoftmaxLSTM(SequenceNet):
    name = "softmax_lstm"

    def __init__(self, joint_dim: int = 8, k: int = 16, hidden: int = 50, image_size: int = 64,
                 channels: Sequence[int] = (32, 32), temperature: float = 1.0):
        super().__init__()
        self.joint_dim, self.k = joint_dim, k
        size = check_k_and_size(k, image_size, [3] * (len(channels) + 1), model="softmax_lstm")
        self.point_scale, self.point_offset = size - 1, (image_size - size) / 2
        self.encoder = conv_stack([3, *channels, k], last_activation=False)
        self.softmax = SpatialSoftmax(temperature, learnable=True)
        self.recurrent = Recurrent(2 * k + joint_dim, hidden, joint_dim)

    def encode(self, frames: torch.Tensor) -> dict[str, torch.Tensor]:
        points, _ = self.softmax(self.encoder(frames))
        return {"rnn_in": points.flatten(1), "points": points}

    def heads(self, hidden, enc):
        return {"joints": self.recurrent.joints(hidden)}

    def loss_terms(self, out, images, joints):
        return {"joints": mse(out["joints"], joints[:, 1:])}
