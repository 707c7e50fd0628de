# spanexp-aggregate: every result.json under `inputs` -> the paper's tables and figures in `out`.
defaults:
  - common
  - paths: default
  - _self_
inputs: [ "${paths.root}/multirun" ]
out: ${paths.results_dir}
figures: true
