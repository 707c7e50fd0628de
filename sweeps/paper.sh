#!/usr/bin/env bash
# Every paper sweep in one command: Tables I-III, the alpha ablation, the generalisation map,
# then the aggregated tables. Finished jobs are cached, so re-running does only what is missing.
#   sweeps/paper.sh                 # seed 0
#   sweeps/paper.sh seed=0,1,2      # any extra overrides go to every sweep (e.g. repeat over seeds)
set -euo pipefail
cd "$(dirname "$0")/.."
RUN=${SPANEXP_RUN:-spanexp-run}
AGG=${SPANEXP_AGGREGATE:-spanexp-aggregate}
for sweep in table1 table2 genmap table3 alpha; do
  echo "== sweep $sweep"
  $RUN -cd sweeps -cn "$sweep" "$@"
done
$AGG
