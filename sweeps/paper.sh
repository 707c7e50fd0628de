#!/usr/bin/env bash
# Every paper sweep in one command: Tables I-III, the alpha ablation, the generalisation map,
# then the aggregated tables. Finished jobs are cached, so re-running does only what is missing.
#   sweeps/paper.sh                 # seed 0
#   sweeps/paper.sh seed=0,1,2      # any extra overrides go to every sweep (e.g. repeat over seeds)
#
# By default two units of work run side by side, one torch thread each (`threads=one`): on 2
# cores two 1-thread trainings do ~1.25x the work of one 2-thread training
# (benchmarks/parallel_jobs.py). The units, longest first: Table III (its one training is ~46%
# of the work), Table I, the alpha sweep one value at a time, then what reuses Table I's
# trainings (Table II, the genmap one model at a time, so that the queue's tail is ~2-min units
# that both slots share, alpha=paper). Each unit's output goes to
# multirun/logs/<unit>.log (follow it with `tail -f`).
# SPANEXP_PAPER_JOBS=1 runs the sweeps one after another at 2 threads instead. The thread count
# changes the floating-point order, so a 1-thread training is another draw than a 2-thread one,
# and it is not part of a training's cache key: whichever ran first is what the cache holds.
set -euo pipefail
cd "$(dirname "$0")/.."
RUN=${SPANEXP_RUN:-spanexp-run}
AGG=${SPANEXP_AGGREGATE:-spanexp-aggregate}
JOBS=${SPANEXP_PAPER_JOBS:-2}
LOGS=${SPANEXP_ROOT:-.}/multirun/logs
UNITS=(table3 table1 "alpha alpha=zero" "alpha alpha=low" "alpha alpha=high" table2
       "genmap model=softmax_lstm" "genmap model=dsae_lstm" "genmap model=mrae" "genmap model=span" "alpha alpha=paper")

run_unit() {  # run_unit "<sweep> [its overrides]" <extra overrides>...
  local unit=($1); shift
  echo "== sweep ${unit[*]} ($(date +%H:%M:%S))"
  $RUN -cd sweeps -cn "${unit[0]}" "${unit[@]:1}" "$@"
}

if ! [[ $JOBS =~ ^[1-9][0-9]*$ ]]; then
  echo "SPANEXP_PAPER_JOBS=$JOBS: give the number of sweeps to run at once, 2 (the default, one thread each) or 1 (one after another, 2 threads)" >&2
  exit 2
fi
if [[ $JOBS == 1 ]]; then
  for sweep in table1 table2 genmap table3 alpha; do run_unit "$sweep" "$@"; done
else
  mkdir -p "$LOGS"
  trap 'kill $(jobs -p) 2>/dev/null || true' INT TERM EXIT
  echo "== $JOBS sweeps at once, one thread each; logs in $LOGS"
  running=0 failed=0
  reap() { wait -n || failed=1; running=$((running - 1)); }  # one unit has ended
  for unit in "${UNITS[@]}"; do
    if (( running >= JOBS )); then reap; fi
    log="$LOGS/${unit// /_}.log"
    echo "== start $unit ($(date +%H:%M:%S)) -> $log"
    (
      rc=0
      run_unit "$unit" threads=one "$@" > "$log" 2>&1 || rc=$?
      if [[ $rc == 0 ]]; then echo "== done $unit ($(date +%H:%M:%S))"
      else echo "== FAILED $unit (exit $rc); the end of $log:" >&2; tail -n 30 "$log" >&2; fi
      exit $rc
    ) &
    running=$((running + 1))
  done
  while (( running > 0 )); do reap; done
  trap - INT TERM EXIT
  if [[ $failed == 1 ]]; then
    echo "finished jobs are kept: fix the error and run the same command again" >&2
    exit 1
  fi
fi
$AGG
