# Table I: picking, default situation, the four models (taught / untaught / all).
#   spanexp-run -cd sweeps -cn table1            (add seed=0,1,2 to repeat over seeds)
# Jobs: 4 (4 trainings, 4 evaluations of 5 positions x 10 trials).
# Time on 2 cores, one job at a time: 32 min 52 s measured in session 2 (SPAN 11 min, Softmax+LSTM 13 min, DSAE and MRAE 3.5 min each); 37 min 3 s in session 3 with a CI run beside it.
defaults:
  - /run
  - /sweep_base
  - _self_
sweep_name: table1
hydra:
  sweeper:
    params:
      model: softmax_lstm,dsae_lstm,mrae,span
