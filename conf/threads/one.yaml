# @package _global_
# For two jobs at once on 2 cores (hydra/launcher=local): one torch thread per job.
trainer:
  threads: 1
eval:
  threads: 1
