# Table II: picking, SPAN, the four situations. Demos and training stay in the default
# situation (train_situation), so the model trains once and is evaluated four times.
#   spanexp-run -cd sweeps -cn table2
# Jobs: 4 (1 training, shared with table1's span job; 4 evaluations of 50 trials).
defaults:
  - /run
  - /sweep_base
  - _self_
sweep_name: table2
hydra:
  sweeper:
    params:
      situation: default,dark,background,obstacles
