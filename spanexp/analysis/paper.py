"""The paper's published numbers (Tables I-III), shown beside ours. Percentages."""
from __future__ import annotations

TABLE1 = {  # model: (taught, untaught, all, all_99ci_text)
    "softmax_lstm": (66.7, 25.0, 48.0, "48.0 +- 18.2"),
    "dsae_lstm": (86.7, 10.0, 56.0, "56.0 +- 18.1"),
    "mrae": (96.7, 10.0, 62.0, "62.0 +- 17.9"),
    "span": (100.0, 100.0, 100.0, "100 - 13.9"),
}
TABLE2 = {s: (100.0, 100.0, 100.0, "100.0 - 13.9") for s in ("default", "dark", "background", "obstacles")}
TABLE3 = {  # situation: (t->t, t->u, u->t, u->u, all, all_99ci_text)
    "default": (85.0, 81.7, 100.0, 85.0, 88.5, "88.5 +- 5.8"),
    "dark": (95.0, 85.0, 100.0, 95.0, 93.5, "93.5 +- 4.5"),
    "background": (83.7, 83.7, 100.0, 80.0, 88.0, "88.0 +- 5.9"),
    "obstacles": (85.0, 78.4, 100.0, 90.0, 88.0, "88.0 +- 5.9"),
}
SITUATION_ROMAN = {"default": "(i)", "dark": "(ii)", "background": "(iii)", "obstacles": "(iv)"}
