"""Text for people: one Table-I-style row per result."""
from __future__ import annotations


def pct(x) -> str:
    return "  n/a " if x is None else f"{100 * x:5.1f}%"


def table_row(result: dict) -> str:
    r, iv = result["success_rate"], result["interval_99"]
    a = iv["all"]
    head = f"{result['model']:<13} {result['task']:<10} {result['situation']:<10}"
    cols = f"taught {pct(r.get('taught'))}  untaught {pct(r.get('untaught'))}  all {pct(r['all'])} " \
           f"(99% Wilson {100 * a['wilson'][0]:.1f}-{100 * a['wilson'][1]:.1f}%, paper-style +-{100 * a['normal_halfwidth']:.1f}%, n={a['n']})"
    return f"{head} {cols}"
