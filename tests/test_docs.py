"""The overrides the README names compose as written: Hydra refuses `key=v` for a key that no
config has (it wants `+key=v`) and `+key=v` for one that the config already has (the README
writes `+` where some task or logger lacks the key), and the READMEs' links reach what they name."""
import re
from typing import Iterator

import pytest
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


def _anchors(markdown: str) -> Iterator[str]:
    """The `#anchor`s GitHub gives a file's headings: lower case, punctuation but `-` and `_`
    dropped, spaces as `-`, a repeated heading numbered from -1."""
    seen: dict[str, int] = {}
    for line in markdown.splitlines():
        m = re.match(r"^#{1,6}\s+(.*)$", line)
        if m:
            slug = re.sub(r"[^\w\- ]", "", m.group(1).strip().replace("`", "").lower()).replace(" ", "-")
            seen[slug] = seen.get(slug, -1) + 1
            yield slug if seen[slug] == 0 else f"{slug}-{seen[slug]}"


@pytest.mark.parametrize("doc", ["README.md", "results/README.md"])
def test_markdown_links_reach_a_file_and_a_heading(doc):
    """A link in the READMEs names a file of the repository and, with `#`, one of its headings:
    a heading renamed (results/README.md grows every session) must not leave links to nowhere."""
    source = ROOT / doc
    broken = []
    for target, anchor in re.findall(r"\]\(([^)#\s]*)(?:#([^)\s]+))?\)", source.read_text()):
        if target.startswith(("http://", "https://", "mailto:")):
            continue
        path = (source.parent / target) if target else source
        if not path.exists():
            broken.append(f"{target} (no such file)")
        elif anchor and path.suffix == ".md" and anchor not in set(_anchors(path.read_text())):
            broken.append(f"{target}#{anchor} (no such heading)")
    assert not broken, f"{doc}: links to nowhere: {broken}"
