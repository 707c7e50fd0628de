# The README's quick default: fewer trials.
defaults:
  - default
trials_per_position: 3
