"""MRAE, the multimodal recurrent autoencoder (Ito et al. 2020 / Yang et al. 2016, Table I).

A convolutional autoencoder's latent vector and the joints go into the LSTM, which predicts
the next joints and, through the decoder, the next image. Sizes for 64x64 (our choice):
conv 3->16->32->64 (4x4, stride 2, pad 1) -> latent 16; decoder mirrors it.
"""
from __future__ import annotations

import torch
from torch import nn

from .base import Recurrent, SequenceNet, mse
from .conv import conv_stack, deconv_stack


class MRAE(SequenceNet):
    name = "mrae"

    def __init__(self, joint_dim: int = 8, latent: int = 16, hidden: int = 50, image_size: int = 64):
        super().__init__()
        if image_size % 8 or image_size < 16:
            raise ValueError(f"task.image_size={image_size}: mrae's stride-2 stack needs a multiple of 8, >= 16")
        if latent < 1:
            raise ValueError(f"model.net.latent={latent} must be >= 1")
        self.joint_dim = joint_dim
        self.side = image_size // 8
        self.encoder = nn.Sequential(conv_stack([3, 16, 32, 64], kernel=4, stride=2, padding=1), nn.Flatten(),
                                     nn.Linear(64 * self.side**2, latent), nn.Tanh())
        self.recurrent = Recurrent(latent + joint_dim, hidden, joint_dim)
        self.to_maps = nn.Sequential(nn.Linear(hidden, 64 * self.side**2), nn.LeakyReLU(0.3))
        self.decoder = deconv_stack([64, 32, 16, 3], kernel=4, stride=2, padding=1)

    def encode(self, frames: torch.Tensor) -> dict[str, torch.Tensor]:
        return {"rnn_in": self.encoder(frames)}

    def heads(self, hidden, enc):
        maps = self.to_maps(hidden).view(-1, 64, self.side, self.side)
        return {"joints": self.recurrent.joints(hidden), "image": self.decoder(maps)}

    def control_heads(self, hidden, enc):
        return {"joints": self.recurrent.joints(hidden)}

    def loss_terms(self, out, images, joints):
        return {"image": mse(out["image"], images[:, 1:]), "joints": mse(out["joints"], joints[:, 1:])}
