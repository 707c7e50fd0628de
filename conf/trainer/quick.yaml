# The README's quick default: a short training that fits the 15-minute main job.
defaults:
  - default
max_epochs: 150
