# Table III: pick-and-place, SPAN, the four situations, 25 block/place combinations x 10
# trials each, reported in the four taught/untaught categories.
#   spanexp-run -cd sweeps -cn table3
# Jobs: 4 (1 training on 27 demos, 4 evaluations of 250 trials).
# Time on 2 cores: ~58 min, estimated (the 300-epoch training, not yet timed alone: twice session 4's 150-epoch 27 min; 4 x 250 trials ~4 min).
defaults:
  - /run
  - /sweep_base
  - override /task: pick_place
  - _self_
sweep_name: table3
hydra:
  sweeper:
    params:
      situation: default,dark,background,obstacles
