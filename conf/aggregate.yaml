# spanexp-aggregate: every result.json under `inputs` -> the paper's tables and figures in `out`.
defaults:
  - common
  - paths: default
  - _self_
inputs: [ "${paths.root}/multirun" ]
out: ${paths.results_dir}
figures: true
tables: all          # or a list of table kinds to write: [table1, table2, table3, alpha, genmap, outcomes,
                     # placement]
                     # (one sweep's jobs fill several kinds: Table II's also give a Table I row)
