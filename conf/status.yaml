# spanexp-status: where each cached training under paths.cache_dir stands (done, running, stopped part-way).
# It only reads: no run folder and no log are written.
defaults:
  - common
  - paths: default
  - override hydra/job_logging: disabled
  - _self_
hydra:
  output_subdir: null
  run:
    dir: .
