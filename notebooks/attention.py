# ---
# jupyter:
#   jupytext:
#     formats: py:percent,ipynb
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # spanexp: attention points and LSTM state of one job
#
# Shows, for one `result.json` (set `SPANEXP_RESULT`, default: the first under `multirun/`),
# the attention-point strip (paper Fig. 5), the LSTM-state PCA (Fig. 6) and what only the
# simulator can measure: each point's distance to the nearest task object and its jitter.

# %%
import json
import os
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

default = next(iter(sorted(Path("multirun").rglob("result.json"))), None)
RESULT = Path(os.environ.get("SPANEXP_RESULT", str(default)))
result = json.loads(RESULT.read_text())
print(result["model"], result["task"], result["situation"], "success", result["success_rate"])

# %%
source = Path(result.get("cached_result", RESULT)).parent
for name in ("strip", "pca"):
    file = result.get("figures", {}).get(name)
    if file and (source / file).is_file():
        img = plt.imread(source / file)
        plt.figure(figsize=(10, 6) if name == "strip" else (5, 4.5))
        plt.imshow(img)
        plt.axis("off")
        plt.title(name)

# %%
rows = [dict(block=t["block_position"], success=t["success"], **{k: v for k, v in t["attention"].items() if k.startswith("mean")})
        for t in result["trials"] if "attention" in t]
pd.DataFrame(rows).groupby("block").mean(numeric_only=True) if rows else "this model has no attention points"
