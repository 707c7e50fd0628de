"""`spanexp-train model=... task=...`: fit a model on the (cached) demos."""
from __future__ import annotations

import hydra
from omegaconf import DictConfig

from ..pipeline import stages
from .common import CONFIG_PATH, friendly


@friendly("spanexp-train")
def run(cfg: DictConfig) -> str:
    ckpt = stages.train_stage(cfg)
    print(f"checkpoint: {ckpt}")
    return str(ckpt)


@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="train")
def main(cfg: DictConfig) -> None:
    run(cfg)


if __name__ == "__main__":
    main()
