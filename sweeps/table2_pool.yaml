# Table II with the nets of three trainings pooled (not in the paper; our choice): SPAN's picking
# recipe trained at seeds 0, 1 and 2 (each its own demos and initial weights), rolled out as one
# policy that sends the arm the mean of the three nets' next joint targets (eval.pool_seeds,
# eval.ensemble). On development trials, under picking's ghosts, each net misses an untaught
# position of its own and three such nets pooled win them (results/README.md, session 55).
#   spanexp-run -cd sweeps -cn table2_pool
# Jobs: 4 (the three trainings are table2's at seed=0, 1, 2, found in the cache where those sweeps
# ran; else each trains first, as long as table1's SPAN training; 4 evaluations of 50 trials, three nets each).
defaults:
  - table2
  - _self_
sweep_name: table2_pool
eval:
  pool_seeds: [1, 2]
