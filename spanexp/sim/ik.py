"""Damped least-squares inverse kinematics of the tool centre point, on a private MjData.

The solver starts from the previous solution and pulls the redundant degree of freedom
towards the home pose, so one position always gets the same smooth IK branch.
"""
from __future__ import annotations

import mujoco
import numpy as np

from . import arm


class IK:
    def __init__(self, model: mujoco.MjModel, damping: float = 0.02, posture_gain: float = 0.05):
        self.model = model
        self.data = mujoco.MjData(model)
        self.site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, arm.TCP_SITE)
        joints = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in arm.JOINT_NAMES]
        self.qadr = np.array([model.jnt_qposadr[j] for j in joints])
        self.dadr = np.array([model.jnt_dofadr[j] for j in joints])
        self.limits = np.asarray(arm.LIMITS) - 1e-3
        self.home = np.asarray(arm.HOME)
        self.damping = damping
        self.posture_gain = posture_gain
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))

    def forward(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """TCP position and rotation matrix at arm joints q."""
        self.data.qpos[self.qadr] = q
        mujoco.mj_kinematics(self.model, self.data)
        return self.data.site_xpos[self.site].copy(), self.data.site_xmat[self.site].reshape(3, 3).copy()

    def solve(self, pos: np.ndarray, rot: np.ndarray, q0: np.ndarray, iters: int = 8) -> np.ndarray:
        """Joints that put the TCP at `pos` with orientation `rot`, starting from q0."""
        q = np.array(q0, dtype=np.float64)
        quat_target = np.empty(4)
        mujoco.mju_mat2Quat(quat_target, rot.reshape(-1))
        quat, quat_err, rot_err = np.empty(4), np.empty(4), np.empty(3)
        eye = np.eye(6)
        for _ in range(iters):
            cur_pos, cur_rot = self.forward(q)
            mujoco.mju_mat2Quat(quat, cur_rot.reshape(-1))
            mujoco.mju_negQuat(quat_err, quat)
            mujoco.mju_mulQuat(quat_err, quat_target, quat_err)
            mujoco.mju_quat2Vel(rot_err, quat_err, 1.0)
            err = np.concatenate([pos - cur_pos, rot_err])
            mujoco.mj_comPos(self.model, self.data)
            mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, self.site)
            jac = np.vstack([self._jacp[:, self.dadr], self._jacr[:, self.dadr]])
            jjt = jac @ jac.T + (self.damping**2) * eye
            dq = jac.T @ np.linalg.solve(jjt, err)
            pinv = jac.T @ np.linalg.solve(jjt, jac)
            dq += (np.eye(7) - pinv) @ (self.posture_gain * (self.home - q))
            q = np.clip(q + dq, -self.limits, self.limits)
        return q
