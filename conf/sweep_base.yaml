# @package _global_
# What every paper sweep shares: the paper protocol (full training, 10 trials per position),
# one stable directory per sweep (re-running the same command reuses finished jobs), and one
# sub-directory per job named by its overrides.
defaults:
  - override /trainer: default
  - override /eval: default
hydra:
  mode: MULTIRUN
  sweep:
    dir: ${paths.root}/multirun/${sweep_name}
    subdir: ${hydra:job.override_dirname}
  job:
    config:
      override_dirname:
        exclude_keys: [hydra/launcher, threads, paths.root, trainer.enable_progress_bar]
