# The README's quick default: the same training as the sweeps (trainer=default's epochs), 3 trials per position.
defaults:
  - default
