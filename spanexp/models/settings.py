"""A model's training settings (the `model.*` values beside `model.net`), checked without torch or
Lightning: a bad value then fails before the ~4 s Lightning import and before any demo is collected
(spanexp.pipeline.specs.validate_model), and SequenceModule runs the same checks when it is built."""
from __future__ import annotations

# constant: Adam at model.lr throughout (the paper is silent; EIPL trains so). cosine: lr falls to 1% of
# model.lr by the last epoch, so late checkpoints differ less from one epoch to the next.
LR_SCHEDULES = ("constant", "cosine")


def check_settings(alpha: float = 1.0, lr: float = 1e-3, joint_feedback: float = 0.0, initial_state: str = "zero",
                   lr_schedule: str = "constant", ema_decay: float = 0.0, average_from_epoch: int = 0,
                   weight_decay: float = 0.0, **_unchecked: object) -> None:
    """Raise ValueError naming the `model.<field>` at fault and its range; TypeError where a value
    is not a number at all. Settings not named here (loss weights, chunk, ...) take any value."""
    if alpha < 0:
        raise ValueError(f"model.alpha={alpha}: the point-loss weight must be >= 0")
    if lr <= 0:
        raise ValueError(f"model.lr={lr} must be > 0")
    if not 0.0 <= joint_feedback <= 1.0:
        raise ValueError(f"model.joint_feedback={joint_feedback} must lie in [0, 1] "
                         "(0 = teacher forcing, 1 = the net's own joint predictions fed back)")
    if initial_state not in ("zero", "learned"):
        raise ValueError(f"model.initial_state={initial_state!r}: use 'zero' (the paper's LSTM) or 'learned'")
    if lr_schedule not in LR_SCHEDULES:
        raise ValueError(f"model.lr_schedule={lr_schedule!r}: use one of {', '.join(LR_SCHEDULES)}")
    if not 0.0 <= ema_decay < 1.0:
        raise ValueError(f"model.ema_decay={ema_decay} must lie in [0, 1) (0 = off; 0.995 averages ~200 steps)")
    if isinstance(average_from_epoch, bool) or not isinstance(average_from_epoch, int) or average_from_epoch < 0:
        raise ValueError(f"model.average_from_epoch={average_from_epoch!r} must be an integer >= 0 (0 = off; "
                         "n = the uniform mean of the weights at the end of epoch n and every epoch after it)")
    if average_from_epoch and ema_decay:
        raise ValueError(f"model.average_from_epoch={average_from_epoch} and model.ema_decay={ema_decay} are two "
                         "weight averages: keep one (model.ema_decay=0 or model.average_from_epoch=0)")
    if isinstance(weight_decay, bool) or not isinstance(weight_decay, (int, float)) or not weight_decay >= 0.0:
        raise ValueError(f"model.weight_decay={weight_decay} must be >= 0 (0 = off: Adam; > 0: AdamW's decoupled "
                         "decay of the conv and linear weights)")
