"""spanexp: SPAN and its baselines in a MuJoCo simulation of the paper's iiwa experiments."""
import os

# MuJoCo picks its GL backend at import time; EGL renders headless (osmesa is absent here).
# Set before anything imports mujoco or dm_control; a user's own MUJOCO_GL wins.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
