# One machine, joblib: two jobs at once on 2 cores, one torch thread each
# (two 2-thread jobs at once slow each other ~4.5x here; DESIGN.md sec. 9).
defaults:
  - joblib
n_jobs: 2
backend: loky
prefer: processes
