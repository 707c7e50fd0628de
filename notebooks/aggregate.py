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
# # spanexp: aggregate sweep results into the paper's tables
#
# Reads every `result.json` under `RESULTS` (any mix of sweeps) and shows Tables I-III, the
# alpha ablation and the generalisation map next to the paper's published numbers.
# Set `SPANEXP_RESULTS` to a sweep directory (default: `multirun/`).

# %%
import os
from pathlib import Path

import pandas as pd
from IPython.display import display

from spanexp.analysis import aggregate as agg

RESULTS = Path(os.environ.get("SPANEXP_RESULTS", "multirun"))
results, skipped = agg.find_results([RESULTS])
print(f"{len(results)} results under {RESULTS}; {len(skipped)} skipped")
for path, why in skipped:
    print("  skipped", path, "-", why)
trials = agg.trials_frame(results)
trials.head()

# %% [markdown]
# ## Table I: picking, default situation, four models

# %%
agg.table1(trials) if not trials.empty else pd.DataFrame()

# %% [markdown]
# ## Table II: SPAN under the four situations, and Table III: pick-and-place

# %%
display(agg.table2(trials)) if not trials.empty else None
display(agg.table3(trials)) if not trials.empty else None

# %% [markdown]
# ## Success per position and model

# %%
if not trials.empty:
    pivot = trials.groupby(["model", "block_position"]).success.mean().unstack(0).mul(100).round(1)
    display(pivot)
    pivot.plot(kind="bar", rot=0, ylabel="success %", figsize=(6, 3))

# %% [markdown]
# ## Pick-and-place: how the trials ended, and where the blocks were set down
#
# `outcomes`: the share of each ending per block position. `placement`: per block and place, the
# median of where the lifted blocks ended, in cm from the sheet's centre along the A..E line
# (+ towards E); a row of one sign for a block position means its start, not the place, sets the miss.

# %%
if not trials.empty:
    display(agg.outcomes_table(trials))
    placement = agg.placement_table(trials)
    if not placement.empty:
        display(placement.pivot_table(index=["situation", "seed", "block_position"], columns="place_position",
                                      values="along_cm").round(1))
