#!/usr/bin/env bash
# Every paper sweep in one command: Tables I-III, the alpha ablation, the generalisation map,
# then the aggregated tables. Finished jobs are cached, so re-running does only what is missing.
#   sweeps/paper.sh                 # seed 0
#   sweeps/paper.sh seed=0,1,2      # any extra overrides go to every sweep (e.g. repeat over seeds)
#
# Two chains run side by side, one torch thread each (`threads=one`): Table III, whose one
# training is ~46% of the work, and the picking sweeps one after another. On 2 cores two
# 1-thread trainings do ~1.25x the work of one 2-thread training (benchmarks/parallel_jobs.py),
# and the two chains take about equally long. SPANEXP_PAPER_CHAINS=1 runs every sweep one after
# another at 2 threads instead (a 1-thread training is another floating-point draw than a
# 2-thread one, and the thread count is not part of a training's cache key).
# Each chain's output goes to multirun/logs/<chain>.log (follow it with `tail -f`).
set -euo pipefail
cd "$(dirname "$0")/.."
RUN=${SPANEXP_RUN:-spanexp-run}
AGG=${SPANEXP_AGGREGATE:-spanexp-aggregate}
CHAINS=${SPANEXP_PAPER_CHAINS:-2}
LOGS=${SPANEXP_ROOT:-.}/multirun/logs

run_sweeps() {  # run_sweeps <extra override> <sweep>... -- <user overrides>
  local extra=$1; shift
  local sweeps=()
  while [[ $1 != -- ]]; do sweeps+=("$1"); shift; done
  shift
  for sweep in "${sweeps[@]}"; do
    echo "== sweep $sweep ($(date +%H:%M:%S))"
    $RUN -cd sweeps -cn "$sweep" $extra "$@"
  done
}

case $CHAINS in
  1)
    run_sweeps "" table1 table2 genmap table3 alpha -- "$@"
    ;;
  2)
    mkdir -p "$LOGS"
    pids=()
    trap 'kill "${pids[@]}" 2>/dev/null || true' INT TERM EXIT
    run_sweeps threads=one table3 -- "$@" > "$LOGS/table3.log" 2>&1 &
    pids+=($!)
    run_sweeps threads=one table1 table2 genmap alpha -- "$@" > "$LOGS/picking.log" 2>&1 &
    pids+=($!)
    echo "== two chains at one thread each: table3 -> $LOGS/table3.log, table1 table2 genmap alpha -> $LOGS/picking.log"
    failed=0
    for i in 0 1; do
      name=$([[ $i == 0 ]] && echo table3 || echo picking)
      if wait "${pids[$i]}"; then
        echo "== chain $name done ($(date +%H:%M:%S))"
      else
        echo "== chain $name FAILED; the end of $LOGS/$name.log:" >&2
        tail -n 30 "$LOGS/$name.log" >&2
        failed=1
      fi
    done
    trap - INT TERM EXIT
    if [[ $failed == 1 ]]; then
      echo "finished jobs are kept: fix the error and run the same command again" >&2
      exit 1
    fi
    ;;
  *)
    echo "SPANEXP_PAPER_CHAINS=$CHAINS: use 2 (two chains side by side, the default) or 1 (one after another)" >&2
    exit 2
    ;;
esac
$AGG
