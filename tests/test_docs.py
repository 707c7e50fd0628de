"""The overrides the README names compose as written: Hydra refuses `key=v` for a key that no
config has (it wants `+key=v`) and `+key=v` for one that the config already has (the README
writes `+` where some task or logger lacks the key)."""
import re

from omegaconf import OmegaConf

from .conftest import ROOT, compose

GROUPS = ("augmentation", "data", "eval", "logger", "model", "selection", "situation", "task", "trainer")
# Keys that exist only with another group option, as the README says beside them.
CONTEXTS = ([], ["task=pick_place"], ["logger=wandb"])


def readme_overrides() -> set[str]:
    found = re.findall(r"`(\+?[a-z_]+(?:\.[a-z_]+)+)=", (ROOT / "README.md").read_text())
    return {k for k in found if k.lstrip("+").split(".")[0] in GROUPS}


def test_readme_overrides_compose_as_written(tmp_path):
    configs = [compose("run", list(ctx), tmp_path) for ctx in CONTEXTS]
    keys = readme_overrides()
    assert len(keys) > 20, keys  # the README's recipe paragraph, not a broken regex
    missing = "__absent__"
    wrong = []
    for key in sorted(keys):
        have = [OmegaConf.select(c, key.lstrip("+"), default=missing) != missing for c in configs]
        if key.startswith("+") and all(have):  # `+` is right where some task lacks the key
            wrong.append(f"{key} (in every config: write it without the +)")
        if not key.startswith("+") and not any(have):
            wrong.append(f"{key} (in no config: write it with the +)")
    assert not wrong, wrong
