"""The world of the paper's experiments: table, yellow block, blue place sheet, front camera.

Everything that a situation or a trial changes (block and sheet position, colours, light,
distractors) is a model field written at reset, so the MJCF is compiled once per task.
Distractors live in a fixed pool of mocap bodies parked under the table when unused; so do
the ghosts of the demos' input frames (ghosts.py), which have no contact and a hidden geom group.
"""
from __future__ import annotations

from . import arm, ghosts, layout
from .situation import DEFAULT_TABLE_RGBA, MAX_DISTRACTORS

CAMERA = "front"
IMAGE_SIZE = 64
PARK_Z = -0.5  # unused distractors wait under the table, out of view and out of contact

_CONTACT = 'friction="1.5 0.02 0.0001" condim="4" solref="0.01 1" solimp="0.95 0.99 0.001"'


def distractor_names() -> list[tuple[str, str]]:
    """(body name, shape) of every distractor slot, in a fixed order."""
    return [(f"distractor_{shape}{i}", shape) for shape, n in MAX_DISTRACTORS.items() for i in range(n)]


def ghost_names() -> list[tuple[str, str]]:
    """(body name, shape) of every ghost slot (sim/ghosts.py), in a fixed order."""
    return [(f"ghost_{shape}{i}", shape) for shape, n in ghosts.MAX_GHOSTS.items() for i in range(n)]


def _distractor_xml(name: str, shape: str, k: int, geom_extra: str = _CONTACT) -> str:
    size = {"box": "0.02 0.02 0.02", "cylinder": "0.02 0.02", "sphere": "0.02"}[shape]
    x = -0.6 - 0.1 * k
    return (
        f'<body name="{name}" mocap="true" pos="{x:.2f} 0 {PARK_Z}">'
        f'<geom name="{name}" type="{shape}" size="{size}" rgba="1 0 0 1" {geom_extra}/></body>'
    )


def _ghost_xml(name: str, shape: str, k: int) -> str:
    """A ghost has no contact and sits in a geom group the camera leaves out unless asked."""
    return _distractor_xml(name, shape, k, f'contype="0" conaffinity="0" group="{ghosts.GROUP}"')


def scene_xml(with_sheet: bool, size: int = IMAGE_SIZE) -> str:
    """MJCF of the whole scene. The picking task has no sheet (as in the paper)."""
    bx, by, bz = layout.BLOCK_HALF
    sx, sy, sz = layout.SHEET_HALF
    table = " ".join(f"{v:g}" for v in DEFAULT_TABLE_RGBA)
    sheet = (
        f'<body name="sheet" mocap="true" pos="{layout.SHEET_ROW_X} 0 {sz}">'
        f'<geom name="sheet" type="box" size="{sx} {sy} {sz}" rgba="0.10 0.25 0.85 1" '
        f'contype="0" conaffinity="0"/></body>'
        if with_sheet
        else ""
    )
    distractors = "\n".join(_distractor_xml(n, s, k) for k, (n, s) in enumerate(distractor_names()))
    # Ghosts come after the obstacles (which keep their mocap ids) and park where they park: the
    # model's extent, and with it the camera's clip planes and every frame's bytes, stay as they were.
    distractors += "\n" + "\n".join(_ghost_xml(n, s, k) for k, (n, s) in enumerate(ghost_names()))
    return f"""
<mujoco model="spanexp_iiwa">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <visual>
    <global offwidth="{size}" offheight="{size}"/>
    <!-- no shadows, no MSAA, coarse tessellation: ~1 ms a 64x64 frame on llvmpipe -->
    <quality shadowsize="0" offsamples="0" numslices="16" numstacks="8"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45" specular="0.05 0.05 0.05"/>
  </visual>
  <default>
    <geom {_CONTACT}/>
    <default class="grip"><geom {_CONTACT} priority="1" contype="2" conaffinity="1"/></default>
  </default>
  <worldbody>
    <light name="top" pos="0.4 0 2.0" dir="0 0 -1" directional="true" castshadow="false"
           diffuse="0.55 0.55 0.55" ambient="0.1 0.1 0.1" specular="0.1 0.1 0.1"/>
    <geom name="floor" type="plane" pos="0 0 -0.75" size="3 3 0.1" rgba="0.25 0.25 0.28 1"/>
    <geom name="table" type="box" pos="0.35 0 -0.02" size="0.75 0.7 0.02" rgba="{table}"/>
    <geom name="backwall" type="box" pos="-0.45 0 0.4" size="0.02 1.2 0.8" rgba="0.80 0.80 0.78 1"
          contype="0" conaffinity="0"/>
    <camera name="{CAMERA}" pos="1.2 0 0.6" xyaxes="0 1 0 -0.559 0 0.829" fovy="45"/>
    {arm.arm_xml()}
    <body name="block" pos="{layout.BLOCK_ROW_X} 0 {bz}">
      <freejoint name="block"/>
      <inertial pos="0 0 0" mass="0.12" diaginertia="1.2e-4 4e-5 1e-4"/>
      <geom name="block" type="box" size="{bx} {by} {bz}" rgba="0.95 0.80 0.05 1"/>
    </body>
    {sheet}
    {distractors}
  </worldbody>
  <equality>{arm.equality_xml()}</equality>
  <actuator>{arm.actuators_xml()}</actuator>
</mujoco>"""
