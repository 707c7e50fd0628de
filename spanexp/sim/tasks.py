"""The paper's two tasks as dm_control suite tasks: `picking` and `pick_place`.

As in the suite, a task is a small class (`initialize_episode`, `before_step`,
`get_observation`, `get_reward`) and physics lives apart from it. The 8-value action is the
next joint targets: 7 arm joints in radians and the gripper command in [0, 1] (1 = closed).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import mujoco as mj
import numpy as np
from dm_control.suite import base

from . import arm, ghosts, layout, scene
from .situation import Distractor, Situation

TASKS = ("picking", "pick_place")
CONTROL_DT = 0.1


@dataclass(frozen=True)
class TaskSpec:
    """What a task config says: its name, episode length, placement noise and render size."""

    name: str = "picking"
    episode_steps: int = 100
    placement_noise: float = 0.005
    image_size: int = scene.IMAGE_SIZE

    def __post_init__(self) -> None:
        if self.name not in TASKS:
            raise ValueError(f"task.name={self.name!r} is unknown: use one of {', '.join(TASKS)}")
        if self.episode_steps < 10:
            raise ValueError(f"task.episode_steps={self.episode_steps} is too short: use at least 10")
        if not 0.0 <= self.placement_noise <= 0.02:
            raise ValueError(f"task.placement_noise={self.placement_noise} must lie in [0, 0.02] m")
        if self.image_size < 32:
            raise ValueError(f"task.image_size={self.image_size} is too small: use at least 32")

    @property
    def with_sheet(self) -> bool:
        return self.name == "pick_place"


@dataclass(frozen=True)
class Trial:
    """Where the block (and the sheet) stand in one episode, before placement noise."""

    block: layout.Slot
    place: Optional[layout.Slot] = None


class IiwaTask(base.Task):
    """Shared logic of both tasks: trial layout, situation, observations, ground truth."""

    def __init__(self, spec: TaskSpec, situation: Situation, random: Optional[np.random.RandomState] = None):
        super().__init__(random=random)
        self.spec = spec
        self.situation = situation
        self.trial = Trial(layout.resolve("C"), layout.resolve("C") if spec.with_sheet else None)
        self.gripper_command = 0.0
        self.block_xy = np.zeros(2)
        self.sheet_xy = np.zeros(2)
        self.ghosts: tuple[Distractor, ...] = ()  # placed by place_ghosts; shown only by render(ghosts=True)
        self._ids: Optional[dict] = None
        self.renderer = None  # a mujoco.Renderer, set by the environment that owns the physics
        self._ghost_option = mj.MjvOption()
        self._ghost_option.geomgroup[ghosts.GROUP] = 1

    # --- episode set-up -------------------------------------------------------------------
    def initialize_episode(self, physics) -> None:
        ids = self._lookup(physics)
        d = physics.data
        d.qpos[ids["arm_q"]] = arm.HOME
        d.qpos[ids["finger_q"]] = 0.0
        d.qvel[:] = 0.0
        noise = self.spec.placement_noise
        jitter = self.random.uniform(-noise, noise, size=4)
        self.block_xy = np.array([layout.BLOCK_ROW_X + jitter[0], self.trial.block.offset + jitter[1]])
        d.qpos[ids["block_q"] : ids["block_q"] + 7] = [*self.block_xy, layout.BLOCK_HALF[2], 1, 0, 0, 0]
        if self.spec.with_sheet and self.trial.place is not None:
            self.sheet_xy = np.array([layout.SHEET_ROW_X + jitter[2], self.trial.place.offset + jitter[3]])
            d.mocap_pos[ids["sheet_mocap"]] = [*self.sheet_xy, layout.SHEET_HALF[2]]
        self._apply_situation(physics)
        d.ctrl[:7] = arm.HOME
        d.ctrl[7] = 0.0
        self.gripper_command = 0.0
        physics.forward()

    def _apply_situation(self, physics) -> None:
        ids, m, d = self._ids, physics.model, physics.data
        s = self.situation
        m.light_diffuse[ids["light"]] = ids["light_diffuse"] * s.light_scale
        m.light_ambient[ids["light"]] = ids["light_ambient"] * s.light_scale
        m.vis.headlight.diffuse[:] = ids["head_diffuse"] * s.light_scale
        m.vis.headlight.ambient[:] = ids["head_ambient"] * s.light_scale
        m.geom_rgba[ids["table"]] = s.table_rgba
        _place(m, d, ids["distractors"], s.distractors, "situation.distractors")
        _place(m, d, ids["ghosts"], self.ghosts, "ghosts")  # the reset's forward() moves them

    def place_ghosts(self, physics) -> None:
        """Move the ghost pool to `self.ghosts` mid-episode (the rest parked). Mocap bodies without
        contact: the kinematics moves them for the next render, the physics is not changed."""
        _place(physics.model, physics.data, self._lookup(physics)["ghosts"], self.ghosts, "ghosts")
        mj.mj_kinematics(physics.model.ptr, physics.data.ptr)

    def _lookup(self, physics) -> dict:
        if self._ids is None:
            m = physics.model
            light = m.name2id("top", "light")
            self._ids = {
                "arm_q": [m.jnt_qposadr[m.name2id(j, "joint")] for j in arm.JOINT_NAMES],
                "finger_q": [m.jnt_qposadr[m.name2id(f, "joint")] for f in ("finger_l", "finger_r")],
                "block_q": m.jnt_qposadr[m.name2id("block", "joint")],
                "block_body": m.name2id("block", "body"),
                "block_geom": m.name2id("block", "geom"),
                "pads": [m.name2id(g, "geom") for g in arm.FINGER_GEOMS],
                "tcp": m.name2id(arm.TCP_SITE, "site"),
                "table": m.name2id("table", "geom"),
                "light": light,
                "light_diffuse": m.light_diffuse[light].copy(),
                "light_ambient": m.light_ambient[light].copy(),
                "head_diffuse": m.vis.headlight.diffuse.copy(),
                "head_ambient": m.vis.headlight.ambient.copy(),
                "distractors": _slots(m, scene.distractor_names()),
                "ghosts": _slots(m, scene.ghost_names()),
            }
            if self.spec.with_sheet:
                self._ids["sheet_mocap"] = m.body_mocapid[m.name2id("sheet", "body")]
        return self._ids

    # --- stepping ---------------------------------------------------------------------------
    def before_step(self, action, physics) -> None:
        action = np.asarray(action, dtype=np.float64)
        lim = np.asarray(arm.LIMITS)
        physics.data.ctrl[:7] = np.clip(action[:7], -lim, lim)
        self.gripper_command = float(np.clip(action[7], 0.0, 1.0))
        physics.data.ctrl[7] = self.gripper_command * arm.GRIPPER_STROKE

    def action_spec(self, physics):
        from dm_env import specs

        lo = np.array([-l for l in arm.LIMITS] + [0.0])
        hi = np.array(list(arm.LIMITS) + [1.0])
        return specs.BoundedArray((arm.N_JOINTS,), np.float64, lo, hi, name="joint_targets")

    # --- observations -------------------------------------------------------------------------
    def joints(self, physics) -> np.ndarray:
        """7 measured arm joints + the gripper *command* (not the measured width)."""
        q = physics.data.qpos[self._lookup(physics)["arm_q"]]
        return np.concatenate([q, [self.gripper_command]]).astype(np.float32)

    def render(self, physics, ghosts: bool = False) -> np.ndarray:
        """The front camera's RGB frame, with the ghosts when asked (a demo's input frame). One
        mujoco.Renderer per physics; never Physics.render in the same process (dm_control's
        context then returns garbage)."""
        option = self._ghost_option if ghosts else None
        self.renderer.update_scene(physics.data.ptr, camera=scene.CAMERA, scene_option=option)
        return self.renderer.render().copy()

    def get_observation(self, physics) -> dict:
        ids = self._lookup(physics)
        obs = {
            "image": self.render(physics),
            "joints": self.joints(physics),
            # Ground truth for analysis only; never fed to models.
            "block_pos": physics.data.xpos[ids["block_body"]].astype(np.float32).copy(),
            "hand_pos": physics.data.site_xpos[ids["tcp"]].astype(np.float32).copy(),
        }
        if self.spec.with_sheet:
            obs["sheet_pos"] = np.array([*self.sheet_xy, 0.0], dtype=np.float32)
        return obs

    def get_reward(self, physics) -> float:
        return float(self.success(physics))

    # --- success -------------------------------------------------------------------------------
    def grasped(self, physics) -> bool:
        ids = self._lookup(physics)
        touching = set()
        for c in physics.data.contact:
            pair = {c.geom1, c.geom2}
            if ids["block_geom"] in pair:
                touching |= pair & set(ids["pads"])
        return len(touching) == 2

    def success(self, physics) -> bool:
        ids = self._lookup(physics)
        block = physics.data.xpos[ids["block_body"]]
        lifted = block[2] - layout.BLOCK_HALF[2]
        if not self.spec.with_sheet:
            return bool(lifted > layout.LIFT_M and self.grasped(physics))
        resting = lifted < layout.RESTING_M
        return bool(layout.on_sheet(block[:2], self.sheet_xy) and resting and not self.grasped(physics)
                    and self.gripper_command < 0.5)


def _slots(m, names: list[tuple[str, str]]) -> list[tuple[int, str, int]]:
    """(geom id, shape, mocap id) of each pool body."""
    return [(m.name2id(n, "geom"), shape, m.body_mocapid[m.name2id(n, "body")]) for n, shape in names]


def _place(m, d, slots: list, objects: tuple[Distractor, ...], what: str) -> None:
    """Put `objects` into the pool's free `slots` of their shape; park the rest under the table."""
    free = {shape: [slot for slot in slots if slot[1] == shape] for shape in ("box", "cylinder", "sphere")}
    used = set()
    for obj in objects:
        if not free[obj.shape]:
            raise ValueError(f"{what}: more of shape {obj.shape!r} than the scene holds ({sum(s[1] == obj.shape for s in slots)})")
        geom, _, mocap = free[obj.shape].pop(0)
        used.add(geom)
        _set_size(m, geom, obj.shape, obj.size)
        m.geom_rgba[geom] = obj.rgba
        d.mocap_pos[mocap] = [obj.pos[0], obj.pos[1], obj.half_height()]
    for k, (geom, _, mocap) in enumerate(slots):
        if geom not in used:
            d.mocap_pos[mocap] = [-0.6 - 0.1 * k, 0.0, scene.PARK_Z]


def _set_size(m, geom: int, shape: str, size) -> None:
    """Resize a geom in place; its bounding radius and box must follow for collisions."""
    full = np.zeros(3)
    full[: len(size)] = size
    m.geom_size[geom] = full
    if shape == "box":
        half = full
    elif shape == "cylinder":
        half = np.array([full[0], full[0], full[1]])
    else:
        half = np.full(3, full[0])
    m.geom_rbound[geom] = float(np.linalg.norm(half)) if shape != "sphere" else full[0]
    m.geom_aabb[geom] = [0, 0, 0, *half]
