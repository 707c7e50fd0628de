"""A trained net as a policy or a figure needs it: the net, its name and its joint bounds.

What `load_checkpoint` gives without the LightningModule around it, so that an evaluation
(and each of its spawned rollout workers) does not import Lightning, about 2.5 s of a
process's start (benchmarks/policy_startup.py). The state_dict keys are the module's
(`net.*`, `joint_bounds`, `bounds_set`), so a checkpoint loads into either, strictly.
"""
from __future__ import annotations

from typing import Any, Mapping

import torch

from .base import SequenceNet
from .registry import build_net


class TrainedNet(torch.nn.Module):
    def __init__(self, net: SequenceNet, name: str, chunk: int = 0, channels_last: bool = True):
        super().__init__()
        self.net, self.name, self.chunk = net, name, int(chunk)
        if channels_last:  # as SequenceModule trains and selects it: the same convolution kernels, the same outputs
            self.net.to(memory_format=torch.channels_last)
        self.register_buffer("joint_bounds", torch.zeros(2, net.joint_dim))
        self.register_buffer("bounds_set", torch.tensor(False))


def trained_net(model_cfg: Mapping[str, Any], state_dict: Mapping[str, torch.Tensor]) -> TrainedNet:
    """The net of a checkpoint's `model` metadata with the checkpoint's weights, in eval mode."""
    net = build_net(model_cfg["net"])
    if model_cfg.get("initial_state", "zero") == "learned":
        net.recurrent.learn_initial_state()
    trained = TrainedNet(net, name=str(model_cfg.get("name", net.name)), chunk=int(model_cfg.get("chunk", 0) or 0))
    trained.load_state_dict(state_dict)
    return trained.eval()
