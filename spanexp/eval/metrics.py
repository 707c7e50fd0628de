"""Success rates and their 99% intervals.

Wilson score interval (ours: it stays inside [0, 1] and behaves at 0% and 100%), and the
normal approximation p +- z sqrt(p(1-p)/n) that the paper reports ("48.0 +- 18.2%" for
24/50), so our numbers compare with its tables.
"""
from __future__ import annotations

import math

Z99 = 2.5758293035489


def wilson(k: int, n: int, z: float = Z99) -> tuple[float, float]:
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def normal_halfwidth(k: int, n: int, z: float = Z99) -> float:
    if n == 0:
        return 1.0
    p = k / n
    return z * math.sqrt(p * (1 - p) / n)


def rate(outcomes: list[bool]) -> dict:
    k, n = int(sum(outcomes)), len(outcomes)
    lo, hi = wilson(k, n)
    return {"k": k, "n": n, "rate": (k / n) if n else None, "wilson_99": [lo, hi],
            "normal_99_halfwidth": normal_halfwidth(k, n)}


def mcnemar_exact(b: int, c: int) -> float:
    """Two-sided exact McNemar p-value for paired outcomes: `b` pairs only the first side won,
    `c` only the second. Ties (both won or both failed) carry no information, so only the
    b + c discordant pairs count, each a fair coin under "no difference"."""
    n = b + c
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(min(b, c) + 1)) / 2 ** n
    return min(1.0, 2 * tail)
