"""`spanexp-eval ckpt_path=... task=... situation=...` (or policy=expert): closed-loop success."""
from __future__ import annotations

import hydra
from omegaconf import DictConfig

from ..analysis.report import table_row
from ..pipeline import stages
from .common import CONFIG_PATH, friendly


@friendly("spanexp-eval")
def run(cfg: DictConfig) -> str:
    result, path = stages.eval_stage(cfg)
    print(table_row(result))
    print(f"result: {path}")
    return str(path)


@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="eval")
def main(cfg: DictConfig) -> None:
    run(cfg)


if __name__ == "__main__":
    main()
