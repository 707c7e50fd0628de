"""SPAN, the paper's model (Sec. III, Fig. 1).

Two encoder blocks that share no weights (valid 3x3 convs 3->16->32->k): the image-feature
block feeds the decoder, the feature-area block goes through a sharp spatial softmax to k
attention points. An LSTMCell takes [points, joints] and predicts the next joints and the
next points; the decoder multiplies a Gaussian heatmap around each predicted point with
the image-feature maps and deconvolves them to the next image.
"""
from __future__ import annotations

from typing import Sequence

import torch
from torch import nn

from .base import Recurrent, SequenceNet, mse
from .conv import conv_stack, deconv_stack, valid_size
from .heatmap import GaussianHeatmap
from .spatial_softmax import SpatialSoftmax


def check_k_and_size(k: int, image_size: int, kernels: Sequence[int], strides: Sequence[int] | None = None,
                     model: str = "span") -> int:
    if k < 1:
        raise ValueError(f"model.net.k={k}: a model needs at least one attention point (k >= 1)")
    out = valid_size(image_size, kernels, strides)
    if out < 4:
        raise ValueError(
            f"task.image_size={image_size} is too small for {model}'s conv stack (kernels {list(kernels)}, "
            f"valid padding leaves {out} px); use images of at least {image_size - out + 4} px"
        )
    return out


class SPAN(SequenceNet):
    name = "span"

    def __init__(self, joint_dim: int = 8, k: int = 5, hidden: int = 50, image_size: int = 64,
                 channels: Sequence[int] = (16, 32), temperature: float = 1e-4, heatmap_size: float = 0.1):
        super().__init__()
        self.joint_dim, self.k = joint_dim, k
        self.map_size = check_k_and_size(k, image_size, [3] * (len(channels) + 1))
        self.point_scale, self.point_offset = self.map_size - 1, (image_size - self.map_size) / 2
        chans = [3, *channels, k]
        self.image_encoder = conv_stack(chans)
        self.key_encoder = conv_stack(chans)
        self.softmax = SpatialSoftmax(temperature)
        self.recurrent = Recurrent(2 * k + joint_dim, hidden, joint_dim)
        self.point_head = nn.Sequential(nn.Linear(hidden, 2 * k), nn.Sigmoid())
        self.heatmap = GaussianHeatmap(self.map_size, self.map_size, heatmap_size)
        self.decoder = deconv_stack(list(reversed(chans)))

    def control_encode(self, frames: torch.Tensor) -> dict[str, torch.Tensor]:
        points, _ = self.softmax(self.key_encoder(frames))
        return {"rnn_in": points.flatten(1), "points": points}

    def encode(self, frames: torch.Tensor) -> dict[str, torch.Tensor]:
        return dict(self.control_encode(frames), feat=self.image_encoder(frames))

    def heads(self, hidden: torch.Tensor, enc: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        points = self.point_head(hidden).view(-1, self.k, 2)
        weighted = self.heatmap(points) * enc["feat"]
        return {"joints": self.recurrent.joints(hidden), "points": points, "image": self.decoder(weighted)}

    def control_heads(self, hidden, enc):
        points = self.point_head(hidden).view(-1, self.k, 2)
        return {"joints": self.recurrent.joints(hidden), "points": points}

    def loss_terms(self, out, images, joints):
        return {
            "image": mse(out["image"], images[:, 1:]),
            "joints": mse(out["joints"], joints[:, 1:]),
            "points": mse(out["points"], out["enc_points"][:, 1:]),
        }

    def forward(self, images, joints, chunk: int = 0, feedback: float = 0.0, feature_noise: float = 0.0):
        out = super().forward(images, joints, chunk, feedback, feature_noise)
        out.pop("enc_feat")  # large and only needed inside
        return out

    def forward_stepwise(self, images, joints):
        out = super().forward_stepwise(images, joints)
        out.pop("enc_feat")
        return out
