"""`spanexp-collect task=... situation=... seed=...`: record the expert's demos to disk."""
from __future__ import annotations

import hydra
from omegaconf import DictConfig

from ..pipeline import stages
from .common import CONFIG_PATH, friendly


@friendly("spanexp-collect")
def run(cfg: DictConfig) -> str:
    dataset = stages.collect_stage(cfg, record=True)
    counts = dataset.manifest["counts"]
    print(f"dataset: {dataset.root}  ({counts['episodes']} episodes, expert success "
          f"{counts['expert_success']}/{counts['episodes']})")
    print(f"preview: {dataset.root / 'preview.png'}  {dataset.root / 'preview.mp4'}")
    return str(dataset.root)


@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="collect")
def main(cfg: DictConfig) -> None:
    run(cfg)


if __name__ == "__main__":
    main()
