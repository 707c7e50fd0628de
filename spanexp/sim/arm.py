"""The KUKA LBR iiwa 7 R800 arm and a 2F-85-like parallel gripper, from primitive geoms.

Kinematics follow the real arm (base->J2 0.34 m, J2->J4 0.40 m, J4->J6 0.40 m, J6->flange
0.126 m); joint limits and torque limits are the manufacturer's. No meshes: nothing is
downloaded, everything is built here.
"""
from __future__ import annotations

import math

JOINT_NAMES = tuple(f"j{i}" for i in range(1, 8))
LIMITS_DEG = (170, 120, 170, 120, 170, 120, 175)
LIMITS = tuple(math.radians(d) for d in LIMITS_DEG)
TORQUE = (176, 176, 110, 110, 110, 40, 40)
KP = (1500, 1500, 800, 800, 400, 300, 200)
# Home pose: tool pointing straight down above the middle of the block row.
HOME = (0.0, 0.5, 0.0, 1.6, 0.0, 1.04, 0.0)
GRIPPER_STROKE = 0.0425  # per finger: 85 mm total opening
GRIPPER_FORCE = 60.0
GRIPPER_KP = 3000.0
TCP_SITE = "tcp"
FINGER_GEOMS = ("finger_l_pad", "finger_r_pad")
N_JOINTS = 8  # 7 arm joints + the gripper command

# Arm geoms touch the world and the objects but never each other (contype 2, conaffinity 1).
_SELF = 'contype="2" conaffinity="1"'
_LINK = f'rgba="0.92 0.47 0.10 1" {_SELF}'
_GREY = f'rgba="0.85 0.85 0.85 1" {_SELF}'
_DARK = f'rgba="0.15 0.15 0.15 1" {_SELF}'


def _joint(i: int, axis: str) -> str:
    lim = LIMITS[i]
    return (
        f'<joint name="j{i + 1}" axis="{axis}" range="{-lim:.5f} {lim:.5f}" '
        f'damping="2" armature="0.1"/>'
    )


def arm_xml() -> str:
    """The arm's body tree (to be placed in <worldbody>), base at the origin."""
    return f"""
<body name="iiwa_base" pos="0 0 0">
  <geom type="cylinder" size="0.07 0.0788" pos="0 0 0.0788" {_GREY}/>
  <body name="link1" pos="0 0 0.1575" gravcomp="1">
    <inertial pos="0 0 0.1" mass="4" diaginertia="0.05 0.05 0.01"/>
    {_joint(0, "0 0 1")}
    <geom type="capsule" fromto="0 0 0 0 0 0.18" size="0.06" {_LINK}/>
    <body name="link2" pos="0 0 0.1825" gravcomp="1">
      <inertial pos="0 0 0.1" mass="4" diaginertia="0.05 0.05 0.01"/>
      {_joint(1, "0 1 0")}
      <geom type="capsule" fromto="0 0 0 0 0 0.2" size="0.06" {_GREY}/>
      <body name="link3" pos="0 0 0.2" gravcomp="1">
        <inertial pos="0 0 0.1" mass="3" diaginertia="0.04 0.04 0.01"/>
        {_joint(2, "0 0 1")}
        <geom type="capsule" fromto="0 0 0 0 0 0.2" size="0.055" {_LINK}/>
        <body name="link4" pos="0 0 0.2" gravcomp="1">
          <inertial pos="0 0 0.1" mass="2.7" diaginertia="0.03 0.03 0.01"/>
          {_joint(3, "0 1 0")}
          <geom type="capsule" fromto="0 0 0 0 0 0.2" size="0.055" {_GREY}/>
          <body name="link5" pos="0 0 0.2" gravcomp="1">
            <inertial pos="0 0 0.1" mass="1.7" diaginertia="0.02 0.02 0.005"/>
            {_joint(4, "0 0 1")}
            <geom type="capsule" fromto="0 0 0 0 0 0.19" size="0.05" {_LINK}/>
            <body name="link6" pos="0 0 0.2" gravcomp="1">
              <inertial pos="0 0 0.03" mass="1.8" diaginertia="0.01 0.01 0.005"/>
              {_joint(5, "0 1 0")}
              <geom type="sphere" size="0.055" {_GREY}/>
              <body name="link7" pos="0 0 0.06" gravcomp="1">
                <inertial pos="0 0 0.03" mass="0.3" diaginertia="0.001 0.001 0.001"/>
                {_joint(6, "0 0 1")}
                <geom type="cylinder" fromto="0 0 0 0 0 0.066" size="0.04" {_DARK}/>
                {_gripper_xml()}
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </body>
</body>"""


def _gripper_xml() -> str:
    """Palm at the flange (0.126 m past J6), two fingers sliding along the tool's x axis."""
    s = GRIPPER_STROKE
    return f"""
<body name="gripper" pos="0 0 0.066" gravcomp="1">
  <inertial pos="0 0 0.04" mass="0.9" diaginertia="0.002 0.002 0.002"/>
  <geom type="cylinder" fromto="0 0 0 0 0 0.05" size="0.038" {_DARK}/>
  <geom type="box" pos="0 0 0.06" size="0.06 0.02 0.012" {_DARK}/>
  <site name="{TCP_SITE}" pos="0 0 0.142" size="0.005" rgba="1 0 0 0"/>
  <body name="finger_l" pos="{s + 0.006:.4f} 0 0.072" gravcomp="1">
    <inertial pos="0 0 0.03" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>
    <joint name="finger_l" type="slide" axis="-1 0 0" range="0 {s}" damping="5" armature="0.01"/>
    <geom type="box" pos="0 0 0.025" size="0.006 0.011 0.025" {_GREY}/>
    <geom name="finger_l_pad" type="box" pos="-0.001 0 0.066" size="0.005 0.011 0.018" {_DARK} class="grip"/>
  </body>
  <body name="finger_r" pos="{-(s + 0.006):.4f} 0 0.072" gravcomp="1">
    <inertial pos="0 0 0.03" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>
    <joint name="finger_r" type="slide" axis="1 0 0" range="0 {s}" damping="5" armature="0.01"/>
    <geom type="box" pos="0 0 0.025" size="0.006 0.011 0.025" {_GREY}/>
    <geom name="finger_r_pad" type="box" pos="0.001 0 0.066" size="0.005 0.011 0.018" {_DARK} class="grip"/>
  </body>
</body>"""


def actuators_xml() -> str:
    """Position actuators with the real torque limits; one actuator drives both fingers."""
    lines = []
    for i in range(7):
        lim = LIMITS[i]
        lines.append(
            f'<position name="a{i + 1}" joint="j{i + 1}" kp="{KP[i]}" dampratio="1" '
            f'ctrlrange="{-lim:.5f} {lim:.5f}" forcerange="{-TORQUE[i]} {TORQUE[i]}"/>'
        )
    lines.append(
        f'<position name="grip" joint="finger_l" kp="{GRIPPER_KP}" dampratio="1" ctrlrange="0 {GRIPPER_STROKE}" '
        f'forcerange="-{GRIPPER_FORCE} {GRIPPER_FORCE}"/>'
    )
    return "\n".join(lines)


def equality_xml() -> str:
    """The right finger mirrors the left one (the 2F-85's linkage does the same)."""
    return '<joint joint1="finger_r" joint2="finger_l" polycoef="0 1 0 0 0" solref="0.005 1"/>'
