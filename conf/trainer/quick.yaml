# The README's quick default: the same training as the sweeps (150 epochs), 3 trials per position.
defaults:
  - default
max_epochs: 150
