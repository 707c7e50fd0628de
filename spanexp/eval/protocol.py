"""The evaluation protocol: which trials, with which seeds, and the rates that come out."""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from ..sim import layout
from ..sim.tasks import Trial
from .metrics import rate

CATEGORIES = {("taught", "taught"): "taught_to_taught", ("taught", "untaught"): "taught_to_untaught",
              ("untaught", "taught"): "untaught_to_taught", ("untaught", "untaught"): "untaught_to_untaught"}


@dataclass(frozen=True)
class Protocol:
    positions: tuple[layout.Slot, ...]
    places: tuple[layout.Slot, ...] = ()
    trials_per_position: int = 10
    seed: int = 100000
    taught: tuple[str, ...] = layout.TAUGHT

    def __post_init__(self) -> None:
        if self.trials_per_position < 1:
            raise ValueError(f"eval.trials_per_position={self.trials_per_position}: run at least 1 trial per position")

    def trials(self) -> list[tuple[Trial, int]]:
        """(trial, seed) for every trial, in a fixed order; seeds from SeedSequence([seed, i])."""
        combos = itertools.product(self.positions, self.places or (None,))
        out = []
        for i, ((block, place), _) in enumerate(
                (c, k) for c in combos for k in range(self.trials_per_position)):
            seed = int(np.random.SeedSequence([self.seed, i]).generate_state(1)[0])
            out.append((Trial(block, place), seed))
        return out

    def is_taught(self, slot: Optional[layout.Slot]) -> bool:
        return slot is not None and slot.label in self.taught


def summarize(records: Sequence[dict], with_places: bool) -> tuple[dict, dict]:
    """Per-trial records -> success_rate {taught, untaught, all (+ 4 categories)} and intervals."""
    groups: dict[str, list[bool]] = {"all": [r["success"] for r in records]}
    groups["taught"] = [r["success"] for r in records if r["taught"]]
    groups["untaught"] = [r["success"] for r in records if not r["taught"]]
    if with_places:
        for (b, p), name in CATEGORIES.items():
            groups[name] = [r["success"] for r in records
                            if ("taught" if r["taught"] else "untaught") == b
                            and ("taught" if r["place_taught"] else "untaught") == p]
    stats = {k: rate(v) for k, v in groups.items()}
    rates = {k: s["rate"] for k, s in stats.items()}
    intervals = {k: {"wilson": s["wilson_99"], "normal_halfwidth": s["normal_99_halfwidth"], "k": s["k"],
                     "n": s["n"]} for k, s in stats.items()}
    return rates, intervals


def per_position(records: Sequence[dict]) -> dict:
    out: dict[str, dict] = {}
    for r in records:
        key = r["block_position"] + (f"->{r['place_position']}" if r.get("place_position") else "")
        d = out.setdefault(key, {"k": 0, "n": 0, "offset": r["block_offset"]})
        d["k"] += int(r["success"])
        d["n"] += 1
    for d in out.values():
        d["rate"] = d["k"] / d["n"]
    return out
