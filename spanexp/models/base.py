"""What every sequence net shares: the LSTM stepped in time, and one API for training
(teacher-forced `forward` over whole sequences, encoders and decoders batched over frames)
and for closed loop (`step`, one frame at a time, same weights, same numbers)."""
from __future__ import annotations

from typing import Optional

import torch
from torch import nn

State = Optional[tuple[torch.Tensor, torch.Tensor]]


class Recurrent(nn.Module):
    """LSTMCell over [features, joints] -> next joints (and any extra heads of the net)."""

    def __init__(self, input_dim: int, hidden: int, joint_dim: int):
        super().__init__()
        if hidden < 1:
            raise ValueError(f"model.net.hidden={hidden} must be >= 1 (the LSTM's state size)")
        self.hidden = hidden
        self.cell = nn.LSTMCell(input_dim, hidden)
        self.joints = nn.Linear(hidden, joint_dim)

    def learn_initial_state(self) -> None:
        """Make (h0, c0) parameters instead of zeros. From a zero state every net trained here
        predicts its first step far off (SPAN: 0.2 rad on the base joint, a fifth of its
        teacher-forced joint error; results/README.md), and a closed loop executes that jump."""
        self.h0 = nn.Parameter(torch.zeros(self.hidden))
        self.c0 = nn.Parameter(torch.zeros(self.hidden))

    def step(self, x: torch.Tensor, state: State) -> tuple[torch.Tensor, tuple[torch.Tensor, torch.Tensor]]:
        if state is None and hasattr(self, "h0"):
            b = x.shape[0]
            state = (self.h0.to(x.dtype).expand(b, -1), self.c0.to(x.dtype).expand(b, -1))
        h, c = self.cell(x, state)
        return h, (h, c)

    def sequence(self, x: torch.Tensor, state: State = None, feedback: float = 0.0) -> tuple[torch.Tensor, State]:
        """x [B, T, I] (joints last) -> hidden states [B, T, H]. The only per-step loop in training.

        `feedback` > 0 feeds the net's own joint prediction back, mixed into the recorded
        joints as in closed loop: (1 - feedback) * recorded + feedback * predicted. Teacher
        forcing alone never shows the net its own errors, so in closed loop a small drift can
        carry it into a neighbouring demo's motion."""
        hs, pred = [], None
        d = self.joints.out_features
        for t in range(x.shape[1]):
            xt = x[:, t]
            if feedback > 0 and pred is not None:
                xt = torch.cat([xt[:, :-d], (1 - feedback) * xt[:, -d:] + feedback * pred.to(xt.dtype)], dim=-1)
            h, state = self.step(xt, state)
            if feedback > 0:
                pred = self.joints(h)
            hs.append(h)
        return torch.stack(hs, dim=1), state


class SequenceNet(nn.Module):
    """Subclasses define `encode`, `heads` and `loss_terms`.

    Shapes: images [B, T, 3, H, W] in [0, 1], joints [B, T, D] normalised. `forward`
    returns predictions for steps 1..T-1 made from steps 0..T-2 (teacher forcing).
    """

    name = "base"
    joint_dim: int
    recurrent: Recurrent
    # Attention point (x, y) in [0, 1] of the feature map -> image pixel = x * scale + offset.
    point_scale: float = 63.0
    point_offset: float = 0.0

    def points_to_pixels(self, points):
        """Feature-map points [..., 2] in [0, 1] -> image (col, row) pixels, where the map's
        cells sit in the image (valid convolutions trim the border)."""
        return points * self.point_scale + self.point_offset

    def encode(self, frames: torch.Tensor) -> dict[str, torch.Tensor]:
        """frames [N, 3, H, W] -> per-frame features; must include 'rnn_in' [N, F]."""
        raise NotImplementedError

    def control_encode(self, frames: torch.Tensor) -> dict[str, torch.Tensor]:
        """What a controller needs of a frame: `encode` without what only an image loss uses.
        Nets whose encoder feeds a decoder override it to skip that work in closed loop."""
        return self.encode(frames)

    def heads(self, hidden: torch.Tensor, enc: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """hidden [N, H] (+ the same frames' encodings) -> predictions for the next step."""
        raise NotImplementedError

    def loss_terms(self, out: dict[str, torch.Tensor], images: torch.Tensor, joints: torch.Tensor) -> dict[str, torch.Tensor]:
        raise NotImplementedError

    def encode_frames(self, frames: torch.Tensor, chunk: int = 0) -> dict[str, torch.Tensor]:
        """`encode` over many frames, in chunks of `chunk` (0 = all at once)."""
        if chunk <= 0 or frames.shape[0] <= chunk:
            return self.encode(frames)
        parts = [self.encode(frames[i:i + chunk]) for i in range(0, frames.shape[0], chunk)]
        return {k: torch.cat([p[k] for p in parts]) for k in parts[0]}

    def heads_frames(self, hidden: torch.Tensor, enc: dict[str, torch.Tensor], chunk: int = 0) -> dict[str, torch.Tensor]:
        """`heads` over many frames, in chunks (the image decoders are most of the cost)."""
        n = hidden.shape[0]
        if chunk <= 0 or n <= chunk:
            return self.heads(hidden, enc)
        parts = [self.heads(hidden[i:i + chunk], {k: v[i:i + chunk] for k, v in enc.items()})
                 for i in range(0, n, chunk)]
        return {k: torch.cat([p[k] for p in parts]) for k in parts[0]}

    def forward(self, images: torch.Tensor, joints: torch.Tensor, chunk: int = 0,
                feedback: float = 0.0, feature_noise: float = 0.0) -> dict[str, torch.Tensor]:
        """Teacher forcing: encoders and decoders over all B*T frames (in chunks), the LSTM in
        time (optionally fed its own joint predictions, see `Recurrent.sequence`).

        `feature_noise` jitters what the LSTM reads of the image (the attention points) and
        nothing else: the losses still compare with the clean points."""
        b, t = images.shape[:2]
        enc = self.encode_frames(images.flatten(0, 1), chunk)
        enc = {k: v.unflatten(0, (b, t)) for k, v in enc.items()}
        feats = enc["rnn_in"][:, :-1]
        if feature_noise > 0:
            feats = feats + torch.randn_like(feats) * feature_noise
        x = torch.cat([feats, joints[:, :-1]], dim=-1)
        hidden, _ = self.recurrent.sequence(x, feedback=feedback)
        now = {k: v[:, :-1].flatten(0, 1) for k, v in enc.items()}
        out = self.heads_frames(hidden.flatten(0, 1), now, chunk)
        out = {k: v.unflatten(0, (b, t - 1)) for k, v in out.items()}
        out["hidden"] = hidden
        out.update({f"enc_{k}": v for k, v in enc.items() if k != "rnn_in"})
        return out

    def forward_stepwise(self, images: torch.Tensor, joints: torch.Tensor) -> dict[str, torch.Tensor]:
        """The reference: one call per time step, exactly as a closed-loop controller runs the
        net, but with autograd. `forward` must give the same numbers, faster."""
        steps, state = [], None
        for t in range(images.shape[1]):
            out, state = self._step(images[:, t], joints[:, t], state)
            steps.append(out)
        stacked = {k: torch.stack([s[k] for s in steps], dim=1) for k in steps[0]}
        result = {k: v[:, :-1] for k, v in stacked.items() if not k.startswith("enc_")}
        result.update({k: v for k, v in stacked.items() if k.startswith("enc_")})
        return result

    def _step(self, image: torch.Tensor, joints: torch.Tensor, state: State, predict_image: bool = True):
        enc = self.encode(image) if predict_image else self.control_encode(image)
        h, state = self.recurrent.step(torch.cat([enc["rnn_in"], joints], dim=-1), state)
        out = self.heads(h, enc) if predict_image else self.control_heads(h, enc)
        out["hidden"] = h
        out.update({f"enc_{k}": v for k, v in enc.items() if k != "rnn_in"})
        return out, state

    def control_heads(self, hidden: torch.Tensor, enc: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """The heads a controller needs (no predicted image); nets with a decoder override it."""
        return self.heads(hidden, enc)

    @torch.no_grad()
    def step(self, image: torch.Tensor, joints: torch.Tensor, state: State = None,
             predict_image: bool = False) -> tuple[dict[str, torch.Tensor], State]:
        """One closed-loop step: image [B, 3, H, W], joints [B, D] -> next-step predictions.
        The image decoder, and the encoder parts only it reads (together about two thirds of
        SPAN's cost), run only when `predict_image` is asked."""
        return self._step(image, joints, state, predict_image)


def mse(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    return torch.mean((a.float() - b.float()) ** 2)
