# Table III: pick-and-place, SPAN, the four situations, 25 block/place combinations x 10
# trials each, reported in the four taught/untaught categories.
#   spanexp-run -cd sweeps -cn table3
# Jobs: 4 (1 training on 27 demos, 4 evaluations of 250 trials).
# Time on 2 cores: the training dominates. With bfloat16 units (AMX-BF16): ~42 min alone at 2 threads
# (seed=2 in session 8: 42 min 14 s, the training 38 min 58 s), ~75 min at 1 thread beside another sweep
# (make paper). On an AVX2-only CPU it trains in float32: 2.6 h (seed=2) to 3.9 h (seed=0) of fitting at
# 1-2 threads (the trainings of sessions 26-28), and the 4 x 250 trials took 13-17 min beside a training (session 29).
# A draw whose attention points miss the sheet at epoch 20 starts over (selection.redraw): ~5 min per
# rejected draw with bf16, ~25 min in float32; seed=2 rejected five (sessions 16 and 27).
defaults:
  - /run
  - /sweep_base
  - override /task: pick_place
  - _self_
sweep_name: table3
selection:
  raw_rollouts: false   # the raw weights' rollouts beside the average are a diagnostic (same weights, checkpoint and
                        # key; tests/test_eval.py): skipping them saves ~4 min of the paper run's critical path (session 39)
hydra:
  sweeper:
    params:
      situation: default,dark,background,obstacles
