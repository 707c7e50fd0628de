"""`spanexp-status [paths.root=...]`: which cached trainings are done, running, or stopped part-way.

A stopped training resumes from its last epoch when the command that started it runs again."""
from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

from .common import CONFIG_PATH, friendly


@friendly("spanexp-status")
def run(cfg: DictConfig) -> list:
    from ..pipeline.status import format_table, trainings

    cache = Path(cfg.paths.cache_dir)
    rows = trainings(cache)
    if not rows:
        print(f"no trainings under {cache / 'train'} (set paths.root=... or SPANEXP_ROOT to the folder you ran from)")
        return rows
    print(format_table(rows))
    if any(r.state == "stopped" for r in rows):
        print("\nA stopped training resumes from its last saved epoch: run the command that started it again "
              "(spanexp-train / spanexp-run / the sweep, with the same overrides).")
    return rows


@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="status")
def main(cfg: DictConfig) -> None:
    run(cfg)


if __name__ == "__main__":
    main()
