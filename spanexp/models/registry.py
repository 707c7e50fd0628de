"""Build a net and its LightningModule from plain config dicts (also from a checkpoint)."""
from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any, Mapping

import torch

from .base import SequenceNet
from .settings import check_settings

if TYPE_CHECKING:  # the module imports Lightning (~2.5 s of a start): only building one needs it
    from .module import SequenceModule
    from .trained import TrainedNet

MODULE_KEYS = ("alpha", "image_weight", "joint_weight", "lr", "alpha_warmup_epochs", "stage1_fraction", "chunk",
               "joint_feedback", "initial_state", "lr_schedule", "ema_decay",
               "average_from_epoch", "weight_decay")


def build_net(net_cfg: Mapping[str, Any]) -> SequenceNet:
    cfg = dict(net_cfg)
    target = cfg.pop("_target_", None)
    if not target:
        raise ValueError("model.net needs a _target_ naming the net class, e.g. spanexp.models.span.SPAN")
    module_name, _, cls_name = target.rpartition(".")
    try:
        cls = getattr(importlib.import_module(module_name), cls_name)
    except (ImportError, AttributeError):
        raise ValueError(f"model.net._target_={target!r} does not name a class") from None
    try:
        return cls(**cfg)
    except TypeError as err:
        raise ValueError(f"model.net: {err}") from None


def _settings(model_cfg: Mapping[str, Any]) -> dict[str, Any]:
    return {k: model_cfg[k] for k in MODULE_KEYS if k in model_cfg}


def check_model(model_cfg: Mapping[str, Any]) -> None:
    """Build the net and check the training settings, as build_module would, without Lightning:
    a bad model value fails in the time of a torch import. Raises ValueError or TypeError."""
    if not isinstance(model_cfg.get("net"), Mapping):
        raise ValueError("model.net is missing: a model group gives its net (model.net._target_ and sizes)")
    build_net(model_cfg["net"])
    check_settings(**_settings(model_cfg))


def build_module(model_cfg: Mapping[str, Any]) -> "SequenceModule":
    """model_cfg: the resolved `model` group (a plain dict)."""
    from .module import SequenceModule

    net_cfg = dict(model_cfg["net"])
    net = build_net(net_cfg)
    kwargs = _settings(model_cfg)
    return SequenceModule(net, name=str(model_cfg.get("name", net.name)), net_config=net_cfg,
                          image_size=int(net_cfg.get("image_size", 64)), **kwargs)


def load_checkpoint(path: str) -> tuple["SequenceModule", dict[str, Any]]:
    """A trained module (eval mode) and the spanexp metadata saved with it."""
    ckpt, meta = _read_checkpoint(path)
    module = build_module(meta["model"])
    module.load_state_dict(ckpt["state_dict"])
    module.eval()
    return module, meta


def load_trained(path: str) -> tuple["TrainedNet", dict[str, Any]]:
    """The trained net without its LightningModule (eval mode) and the metadata: what a policy,
    a rollout worker or a figure needs, without importing Lightning."""
    from .trained import trained_net

    ckpt, meta = _read_checkpoint(path)
    return trained_net(meta["model"], ckpt["state_dict"]), meta


def _read_checkpoint(path: str) -> tuple[dict[str, Any], dict[str, Any]]:
    from ..io import CorruptArtefact

    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=True)
    except FileNotFoundError:
        raise
    except Exception as err:  # torch raises several types for a damaged zip/pickle
        raise CorruptArtefact(f"{path}: unreadable checkpoint ({type(err).__name__}: {str(err)[:200]}). Rebuild it "
                              "with spanexp-train (same overrides), after deleting its run directory") from None
    meta = ckpt.get("spanexp")
    if meta is None:
        raise ValueError(f"{path} is not a spanexp checkpoint (no 'spanexp' metadata): train it with spanexp-train")
    return ckpt, meta
