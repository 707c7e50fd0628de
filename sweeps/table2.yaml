# Table II: picking, SPAN, the four situations. Demos and training stay in the default
# situation (train_situation), so the model trains once and is evaluated four times.
#   spanexp-run -cd sweeps -cn table2
# Jobs: 4 (1 training, shared with table1's span job; 4 evaluations of 50 trials).
# Time on 2 cores: 1 min 5-15 s measured after table1 (~13 min alone: the training + 4 evaluations).
defaults:
  - /run
  - /sweep_base
  - _self_
sweep_name: table2
hydra:
  sweeper:
    params:
      situation: default,dark,background,obstacles
