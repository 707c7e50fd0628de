"""`spanexp-run`: the whole job (collect -> train -> eval), every stage cached.

The job's result.json is also written into Hydra's job directory, so one multirun's
directory holds one result per job for `spanexp-aggregate`.
"""
from __future__ import annotations

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from .. import io
from ..analysis.report import table_row
from ..pipeline import stages
from .common import CONFIG_PATH, friendly


@friendly("spanexp-run")
def run(cfg: DictConfig) -> str:
    result, path = stages.eval_stage(cfg)
    try:
        job_dir = Path(HydraConfig.get().runtime.output_dir)
    except ValueError:
        job_dir = None
    if job_dir is not None:
        # a cached result may come from another sweep's job; this copy belongs to this sweep
        io.write_json(job_dir / "result.json", dict(result, cached_result=str(path), sweep=cfg.get("sweep_name")))
    print(table_row(result))
    print(f"result: {job_dir / 'result.json' if job_dir else path}")
    return str(path)


@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="run")
def main(cfg: DictConfig) -> None:
    run(cfg)


if __name__ == "__main__":
    main()
