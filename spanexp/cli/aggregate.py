"""`spanexp-aggregate inputs=[dir,...] out=results`: result files -> paper tables + figures."""
from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

from ..analysis.aggregate import aggregate
from .common import CONFIG_PATH, friendly


@friendly("spanexp-aggregate")
def run(cfg: DictConfig) -> dict:
    inputs = [str(p) for p in cfg.inputs]
    missing = [p for p in inputs if not Path(p).exists()]
    if missing:
        raise FileNotFoundError(f"inputs {missing} do not exist: point inputs=[...] at sweep directories")
    if not any(next(Path(p).rglob("result.json"), None) for p in inputs):
        raise FileNotFoundError(f"inputs {inputs} hold no result.json: run a sweep first (spanexp-run -cd sweeps "
                                "-cn table1) or point inputs=[...] at the folders it wrote (multirun/<sweep>)")
    summary = aggregate(inputs, Path(cfg.out), figures=bool(cfg.figures), tables=cfg.get("tables", "all"))
    print(f"{summary['results']} results read, {len(summary['skipped'])} skipped")
    for name, path in summary["tables"].items():
        print(f"\n## {name}  ({path})\n{Path(path).read_text()}")
    for name, path in summary["figures"].items():
        print(f"figure {name}: {path}")
    return summary


@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="aggregate")
def main(cfg: DictConfig) -> None:
    run(cfg)


if __name__ == "__main__":
    main()
