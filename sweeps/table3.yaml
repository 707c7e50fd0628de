# Table III: pick-and-place, SPAN, the four situations, 25 block/place combinations x 10
# trials each, reported in the four taught/untaught categories.
#   spanexp-run -cd sweeps -cn table3
# Jobs: 4 (1 training on 27 demos, 4 evaluations of 250 trials).
# Time on 2 cores: ~42 min alone at 2 threads (seed=2 in session 8: 42 min 14 s, the training 38 min 58 s);
# ~75 min at 1 thread beside another sweep (make paper). A draw whose attention points miss the sheet at
# epoch 20 starts over (selection.redraw), ~5 min per rejected draw: seed=2 rejected five (session 16).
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
