# Table III with the nets of three trainings pooled (not in the paper; our choice): table3's recipe
# trained at seeds 0, 1 and 2 (each its own demos and initial weights), rolled out as one policy
# that sends the arm the mean of the three nets' next joint targets (eval.pool_seeds, eval.ensemble).
# On development trials three such nets set more blocks on the sheet together than any one alone
# (results/README.md, session 49).
#   spanexp-run -cd sweeps -cn table3_pool
# Jobs: 4 (the three trainings are table3's at seed=0, 1, 2, found in the cache where those sweeps ran;
# else each trains first, as long as table3's own; 4 evaluations of 250 trials, three nets each).
defaults:
  - table3
  - _self_
sweep_name: table3_pool
eval:
  pool_seeds: [1, 2]
