# Tests: a handful of steps.
defaults:
  - default
max_epochs: 2
precision: "32-true"
enable_progress_bar: false
threads: 1
