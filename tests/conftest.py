"""Shared fixtures: Hydra composition against the real conf/ and tiny real datasets."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("WANDB_MODE", "offline")

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"


def compose(config_name: str, overrides: list[str], root: Path):
    """Compose a primary config as the CLI would, with every output under `root`."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    with initialize_config_dir(version_base="1.3", config_dir=str(CONF)):
        return hydra_compose(config_name=config_name, overrides=[f"paths.root={root}", *overrides])


@pytest.fixture
def compose_cfg(tmp_path):
    def _compose(config_name: str, overrides: list[str] = ()):
        return compose(config_name, list(overrides), tmp_path)

    return _compose


@pytest.fixture
def cpu(monkeypatch):
    """Pretend to run on a CPU with the given flags (precision `auto` reads them)."""
    from spanexp.models import precision

    def _set(flags):
        monkeypatch.setattr(precision, "cpu_info", lambda: ("test CPU", frozenset(flags)))
    return _set


@pytest.fixture(scope="session")
def tiny_picking(tmp_path_factory):
    """3 real picking demos (one per taught position), collected once per test session."""
    from spanexp.pipeline import stages

    root = tmp_path_factory.mktemp("tiny")
    cfg = compose("collect", ["task.demos.per_position=1", "preview=false"], root)
    return stages.collect_stage(cfg, progress=False)


def synthetic_dataset(root: Path, episodes: int = 4, steps: int = 12, size: int = 64, joint_dim: int = 8,
                      task: str = "picking"):
    """A tiny dataset with learnable structure: a bright square whose column follows joint 0."""
    import numpy as np

    from spanexp.data import dataset as ds
    from spanexp.data import episode as ep

    rng = np.random.default_rng(0)
    entries = []
    for i in range(episodes):
        t = np.linspace(0, 1, steps)
        joints = np.stack([np.sin(2 * np.pi * (t + i / episodes) + d) for d in range(joint_dim)], 1).astype(np.float32)
        images = np.full((steps, size, size, 3), 40, np.uint8)
        for s in range(steps):
            c = int((joints[s, 0] + 1) / 2 * (size - 12)) + 2
            images[s, 20:30, c:c + 8] = (240, 200, 20)
        images = np.clip(images + rng.integers(0, 5, images.shape), 0, 255).astype(np.uint8)
        e = ep.Episode(images, joints, {"name": ds.episode_name(i), "block_position": "ACE"[i % 3], "success": True})
        sha = ep.save(root / ds.episode_name(i), e)
        entries.append({"file": ds.episode_name(i), "sha256": sha, "steps": steps, "success": True,
                        "block_position": "ACE"[i % 3], "place_position": None})
    return ds.write_manifest(root, entries, {"task": task, "situation": "synthetic", "seed": 0, "image_size": size,
                                             "joint_dim": joint_dim, "episode_steps": steps, "key": "synthetic"})


@pytest.fixture(scope="session")
def synthetic(tmp_path_factory):
    return synthetic_dataset(tmp_path_factory.mktemp("synthetic"))


@pytest.fixture(scope="session")
def synthetic32(tmp_path_factory):
    """The same at 32x32: the overfitting checks run many steps."""
    return synthetic_dataset(tmp_path_factory.mktemp("synthetic32"), size=32)
