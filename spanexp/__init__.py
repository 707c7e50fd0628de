"""spanexp: SPAN and its baselines in a MuJoCo simulation of the paper's iiwa experiments."""
import os

# MuJoCo picks its GL backend at import time; EGL renders headless (osmesa is absent here).
# Set before anything imports mujoco or dm_control; a user's own MUJOCO_GL wins.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"


def _register_resolvers() -> None:
    """`${spanexp_cwd:}`: the launch directory, usable where Hydra's own `${hydra:runtime.cwd}`
    is not (the sweeper resolves `hydra.sweep.dir` before any job's HydraConfig exists)."""
    try:
        from omegaconf import OmegaConf
    except ImportError:  # pragma: no cover - omegaconf is a dependency
        return
    if not OmegaConf.has_resolver("spanexp_cwd"):
        OmegaConf.register_new_resolver("spanexp_cwd", os.getcwd)


_register_resolvers()
