"""Several trained nets as one Policy: each steps on the same image and measured joints, the
arm gets the mean (or the per-joint median) of their next joint targets.

Why (our choice; the paper runs one net): along one training, an untaught position is won at
one kept checkpoint and lost at the next, 10 epochs apart, the losing nets drifting into one
taught neighbour's motion or the other's (results/README.md, sessions 44-47); a uniform
average of the weights holds such a position only at about its checkpoints' mean level
(session 45). Averaging what the nets do, each with its own LSTM state, is the other way to
pool them. Measured (session 48): one training's late checkpoints pooled win what their members
win on average; the nets of three trainings, which miss in different places, won more at four of
five pools. The mean is not a vote: a pool can follow the one member that drifts. The first net's `info` (its attention points and LSTM state) stands for the
ensemble in the videos and metrics: the nets' points are not in a common order."""
from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np


REDUCTIONS = {"mean": np.mean, "median": np.median}


class EnsemblePolicy:
    """`reduce`: how the nets' next joint targets become the arm's, per joint: `mean`, or `median`,
    which with three nets follows the two nearest each other rather than being pulled by the third."""

    def __init__(self, policies: Sequence, reduce: str = "mean"):
        if len(policies) < 2:
            raise ValueError(f"an ensemble needs at least 2 policies, got {len(policies)}")
        if reduce not in REDUCTIONS:
            raise ValueError(f"reduce={reduce!r}: use one of {sorted(REDUCTIONS)}")
        self.reduce = REDUCTIONS[reduce]
        dims = {p.joint_dim for p in policies}
        if len(dims) != 1:
            raise ValueError(f"the ensemble's nets take different joint counts {sorted(dims)}: "
                             "pool checkpoints of one task only")
        self.policies = list(policies)
        self.name = policies[0].name
        self.net = policies[0].net  # for points_to_pixels, as ModelPolicy

    @property
    def joint_dim(self) -> int:
        return self.policies[0].joint_dim

    def reset(self, context: Optional[dict[str, Any]] = None) -> None:
        for p in self.policies:
            p.reset(context)

    def act(self, image: np.ndarray, joints: np.ndarray) -> np.ndarray:
        return self.reduce([p.act(image, joints) for p in self.policies], axis=0)

    @property
    def info(self) -> dict[str, np.ndarray]:
        return self.policies[0].info
