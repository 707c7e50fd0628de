"""One closed-loop trial: the policy drives the simulated arm for the episode's 100 steps."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ..sim.env import IiwaEnv
from ..sim.tasks import Trial
from . import attention


@dataclass
class TrialResult:
    success: bool
    frames: Optional[np.ndarray] = None  # uint8 [T, H, W, 3] when recorded
    joints: Optional[np.ndarray] = None  # measured [T, D]
    info: dict[str, np.ndarray] = field(default_factory=dict)  # stacked policy info [T, ...]
    objects_px: Optional[np.ndarray] = None  # [T, M, 2] task objects in the image
    block_pos: Optional[np.ndarray] = None  # [T, 3] the block in the world (analysis only)
    attention: Optional[dict] = None
    sheet_xy: Optional[np.ndarray] = None  # pick-and-place: the sheet's centre (analysis only)
    hand_pos: Optional[np.ndarray] = None  # [T, 3] the gripper's centre in the world (analysis only)


def run_trial(env: IiwaEnv, policy, trial: Trial, seed: int, record: bool = False,
              points_to_px=None) -> TrialResult:
    """Reset the sim for `trial`, then image + measured joints -> policy -> joint targets."""
    ts = env.reset(trial, seed)
    policy.reset({"block_xy": env.task.block_xy.copy(),
                  "sheet_xy": env.task.sheet_xy.copy() if env.spec.with_sheet else None, "seed": seed})
    frames, joints, infos, objects, blocks, hands = [], [], [], [], [], []
    for step in range(env.spec.episode_steps):
        obs = ts.observation
        if record:
            frames.append(obs["image"])
        joints.append(obs["joints"])
        objects.append(_objects_px(env, obs))
        blocks.append(obs["block_pos"])
        hands.append(obs["hand_pos"])
        if step == env.spec.episode_steps - 1:
            break
        action = policy.act(obs["image"], obs["joints"])
        infos.append(dict(policy.info))
        ts = env.step(action)
    result = TrialResult(env.success(), np.stack(frames) if record else None, np.stack(joints),
                         objects_px=np.stack(objects), block_pos=np.stack(blocks),
                         sheet_xy=env.task.sheet_xy.copy() if env.spec.with_sheet else None, hand_pos=np.stack(hands))
    if infos and infos[0]:
        result.info = {k: np.stack([i[k] for i in infos]) for k in infos[0]}
    if points_to_px is not None and "enc_points" in result.info:
        px = points_to_px(result.info["enc_points"])
        result.attention = attention.point_stats(px, result.objects_px[: len(px)], OBJECTS[: result.objects_px.shape[1]])
    return result


OBJECTS = ("block", "hand", "sheet")  # the order of _objects_px


def _objects_px(env: IiwaEnv, obs: dict) -> np.ndarray:
    pts = [obs["block_pos"], obs["hand_pos"]]
    if "sheet_pos" in obs:
        pts.append(obs["sheet_pos"])
    return env.project(np.stack(pts))
