"""Text for people: one Table-I-style row per result."""
from __future__ import annotations


from ..eval.protocol import CATEGORIES


def pct(x) -> str:
    return "  n/a " if x is None else f"{100 * x:5.1f}%"


def table_row(result: dict) -> str:
    r, iv = result["success_rate"], result["interval_99"]
    a = iv["all"]
    head = f"{result['model']:<13} {result['task']:<10} {result['situation']:<10}"
    if "taught_to_taught" in r:  # pick-and-place: `taught` groups trials by the block only; the categories add the place
        cols = f"block taught {pct(r.get('taught'))} untaught {pct(r.get('untaught'))}  " + "".join(
            f"{b[0]}->{p[0]} {pct(r.get(key))}  " for (b, p), key in CATEGORIES.items())
    else:
        cols = f"taught {pct(r.get('taught'))}  untaught {pct(r.get('untaught'))}  "
    cols += f"all {pct(r['all'])} (99% Wilson {100 * a['wilson'][0]:.1f}-{100 * a['wilson'][1]:.1f}%, paper-style +-{100 * a['normal_halfwidth']:.1f}%, n={a['n']})"
    return f"{head} {cols}"
