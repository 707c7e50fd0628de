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


@pytest.fixture(scope="session")
def tiny_picking(tmp_path_factory):
    """3 real picking demos (one per taught position), collected once per test session."""
    from spanexp.pipeline import stages

    root = tmp_path_factory.mktemp("tiny")
    cfg = compose("collect", ["task.demos.per_position=1", "preview=false"], root)
    return stages.collect_stage(cfg, progress=False)
