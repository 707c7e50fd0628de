"""A dm_env environment for one task + situation, compiled once and reused for many trials."""
from __future__ import annotations

from typing import Optional

import dm_env
import mujoco as mj
import numpy as np
from dm_control import mujoco
from dm_control.rl import control

from . import layout, scene
from .situation import Situation
from .tasks import CONTROL_DT, IiwaTask, TaskSpec, Trial


class IiwaEnv:
    """`reset(trial, seed)` then `step(joint_targets)` for `spec.episode_steps` steps.

    A thin layer over dm_control's `control.Environment`: it chooses the trial (block and
    sheet position) and the seed of the placement noise before each reset.
    """

    def __init__(self, spec: TaskSpec, situation: Situation):
        self.spec = spec
        self.physics = mujoco.Physics.from_xml_string(scene.scene_xml(spec.with_sheet, spec.image_size))
        self.task = IiwaTask(spec, situation, random=np.random.RandomState(0))
        self.task.renderer = mj.Renderer(self.physics.model.ptr, spec.image_size, spec.image_size)
        self._env = control.Environment(
            self.physics,
            self.task,
            time_limit=spec.episode_steps * CONTROL_DT - 1e-6,
            control_timestep=CONTROL_DT,
        )

    def reset(self, trial: Trial, seed: int) -> dm_env.TimeStep:
        if self.spec.with_sheet and trial.place is None:
            raise ValueError("pick_place needs a place position for each trial")
        self.task.trial = trial
        self.task._random = np.random.RandomState(seed)  # dm_control's Task keeps it here
        return self._env.reset()

    def step(self, action: np.ndarray) -> dm_env.TimeStep:
        return self._env.step(action)

    def success(self) -> bool:
        return self.task.success(self.physics)

    def ground_truth(self) -> dict:
        """Object, sheet and hand positions in the world, for analysis only."""
        ids = self.task._lookup(self.physics)
        data = self.physics.data
        out = {"block": data.xpos[ids["block_body"]].copy(), "hand": data.site_xpos[ids["tcp"]].copy()}
        if self.spec.with_sheet:
            out["sheet"] = np.array([*self.task.sheet_xy, 0.0])
        return out

    def segmentation(self) -> np.ndarray:
        """Geom id per pixel of the current frame (-1 = background), from the same renderer."""
        renderer = self.task.renderer
        renderer.enable_segmentation_rendering()
        try:
            renderer.update_scene(self.physics.data.ptr, camera=scene.CAMERA)
            seg = renderer.render()[..., 0].copy()
        finally:
            renderer.disable_segmentation_rendering()
        return seg

    def geom_id(self, name: str) -> int:
        return self.physics.model.name2id(name, "geom")

    def project(self, points_world: np.ndarray) -> np.ndarray:
        """World points [N, 3] -> (column, row) pixel coordinates in the camera image."""
        return project(self.physics, points_world, self.spec.image_size)

    def close(self) -> None:
        if self.task.renderer is not None:
            self.task.renderer.close()
            self.task.renderer = None


def project(physics, points_world: np.ndarray, size: int) -> np.ndarray:
    """Pinhole projection through the front camera; (col, row) with (0, 0) at the top left."""
    cam = physics.model.name2id(scene.CAMERA, "camera")
    pos = physics.data.cam_xpos[cam]
    rot = physics.data.cam_xmat[cam].reshape(3, 3)
    fovy = np.deg2rad(physics.model.cam_fovy[cam])
    f = 0.5 * size / np.tan(fovy / 2)
    rel = (np.atleast_2d(points_world) - pos) @ rot  # camera frame: x right, y up, -z forward
    col = size / 2 + f * rel[:, 0] / -rel[:, 2]
    row = size / 2 - f * rel[:, 1] / -rel[:, 2]
    return np.stack([col, row], axis=1)


def make_env(spec: TaskSpec, situation: Situation) -> IiwaEnv:
    return IiwaEnv(spec, situation)


def default_trial(spec: TaskSpec, block: layout.Position = "C", place: Optional[layout.Position] = None) -> Trial:
    return Trial(layout.resolve(block), layout.resolve(place if place is not None else "C") if spec.with_sheet else None)
